# ASan + UBSan for the whole build. Any report aborts the process (so CTest fails).
if(TSTSIM_SANITIZE)
  set(_san -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_compile_options(${_san})
  add_link_options(${_san})
endif()
