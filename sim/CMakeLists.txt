# vbc_sim: scaffold only; the component's sources arrive with its issue.
add_library(vbc_sim INTERFACE)
add_library(vbc::sim ALIAS vbc_sim)
target_include_directories(vbc_sim INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
