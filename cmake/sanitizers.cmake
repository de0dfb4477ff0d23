# FUZZYRL_SANITIZE=address,undefined (preset asan) or thread (preset tsan).
if(FUZZYRL_SANITIZE)
  add_compile_options(-fsanitize=${FUZZYRL_SANITIZE} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${FUZZYRL_SANITIZE})
  if(FUZZYRL_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()
