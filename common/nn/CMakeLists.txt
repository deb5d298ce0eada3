# ssc::nn: reverse-mode autodiff over Eigen float32 tensors, parameters, optimizers,
# checkpoints.
add_library(ssc_nn
  checkpoint.cc
  graph.cc
  kernels.cc
  parallel.cc
  ops.cc
  ops_conv.cc
  optim.cc
  params.cc
)
add_library(ssc::nn ALIAS ssc_nn)
target_include_directories(ssc_nn PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_nn
  PUBLIC ssc::base Eigen3::Eigen
  PRIVATE ssc_warnings ssc_arch)
# The kernels are the hot path of every learner and actor: always optimise them fully.
set_source_files_properties(ops.cc ops_conv.cc optim.cc parallel.cc PROPERTIES COMPILE_OPTIONS "-O3")
# g++ 12 reports false positives inside Eigen's AVX-512 intrinsics wrappers.
target_compile_options(ssc_nn PRIVATE -Wno-maybe-uninitialized)

# The hot kernels once per instruction set, chosen at run time (kernels.h). Each path's
# kernels_isa.cc gets its own flags (never ssc_arch's -march=native: the plain path must stay
# baseline x86-64 even then, hence the -mno-* too), and its object is partially linked with
# the section groups dissolved and every symbol but its entry made local: the Eigen and
# standard-library templates it instantiates have the same mangled names in every path and
# in the rest of the program, and the linker would otherwise keep one copy of each for all.
# tests/unit/nn checks the objects (one global symbol; no zmm in avx2, no ymm/zmm in plain).
set(ssc_nn_isa_id_plain 0)
set(ssc_nn_isa_id_avx2 1)
set(ssc_nn_isa_id_avx512 2)
set(ssc_nn_isa_flags_plain -march=x86-64 -mtune=generic -mno-avx)
set(ssc_nn_isa_flags_avx2 -march=x86-64 -mtune=generic -mavx2 -mfma -mno-avx512f)
set(ssc_nn_isa_flags_avx512 -march=x86-64 -mtune=generic -mavx2 -mfma -mavx512f -mavx512dq -mavx512bw -mavx512vl)
set(ssc_nn_isa_entry_plain SscNnKernelsPlain)
set(ssc_nn_isa_entry_avx2 SscNnKernelsAvx2)
set(ssc_nn_isa_entry_avx512 SscNnKernelsAvx512)
foreach(isa IN ITEMS plain avx2 avx512)
  set(target ssc_nn_kernels_${isa})
  add_library(${target} OBJECT kernels_isa.cc)
  target_compile_definitions(${target} PRIVATE SSC_NN_KERNEL_ISA=${ssc_nn_isa_id_${isa}})
  # -fno-gnu-unique: the function-local statics of inline functions (Eigen's cache sizes) become
  # weak symbols objcopy can make local, not STB_GNU_UNIQUE ones it must leave global.
  target_compile_options(${target} PRIVATE -O3 ${ssc_nn_isa_flags_${isa}} -fno-gnu-unique -Wno-maybe-uninitialized)
  target_link_libraries(${target} PRIVATE ssc::base Eigen3::Eigen ssc_warnings)
  set(local ${CMAKE_CURRENT_BINARY_DIR}/kernels_${isa}.o)
  add_custom_command(OUTPUT ${local}
    COMMAND ${CMAKE_LINKER} -r --force-group-allocation -o ${local}.partial $<TARGET_OBJECTS:${target}>
    COMMAND ${CMAKE_OBJCOPY} --keep-global-symbol=${ssc_nn_isa_entry_${isa}} ${local}.partial ${local}
    DEPENDS ${target} $<TARGET_OBJECTS:${target}>
    COMMENT "nn kernels (${isa}): one object, every symbol local but ${ssc_nn_isa_entry_${isa}}"
    VERBATIM COMMAND_EXPAND_LISTS)
  target_sources(ssc_nn PRIVATE ${local})
  set_property(GLOBAL APPEND PROPERTY SSC_NN_KERNEL_OBJECTS "${isa}=${local}=${ssc_nn_isa_entry_${isa}}")
endforeach()
