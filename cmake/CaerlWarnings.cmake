add_library(caerl_warnings INTERFACE)
target_compile_options(caerl_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wold-style-cast
  -Wnon-virtual-dtor -Woverloaded-virtual
  $<$<BOOL:${CAERL_WERROR}>:-Werror>)

add_library(caerl_sanitizers INTERFACE)
option(CAERL_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
if(CAERL_SANITIZE)
  target_compile_options(caerl_sanitizers INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(caerl_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
