# GRANTRAJ_SANITIZE=ON: ASan + UBSan on every target, aborting on the first report.
if(GRANTRAJ_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
