# Benchmarks: one subfolder each (transport, nn, env, learning, system); each prints one JSON line.
