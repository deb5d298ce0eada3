# Integration tests: one subfolder per module.
