# vbc_policy: scaffold only; the component's sources arrive with its issue.
add_library(vbc_policy INTERFACE)
add_library(vbc::policy ALIAS vbc_policy)
target_include_directories(vbc_policy INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
