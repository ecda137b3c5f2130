# omnimapper_set_warnings(target): the one place warnings are set.
function(omnimapper_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()

# omnimapper_add_library(name SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Declares omnimapper_<name> with the alias omnimapper::<name>, exported as
# omnimapper::<name> for find_package consumers.
function(omnimapper_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(omnimapper_${name} ${ARG_SOURCES})
  add_library(omnimapper::${name} ALIAS omnimapper_${name})
  set_target_properties(omnimapper_${name} PROPERTIES EXPORT_NAME ${name}
                        OUTPUT_NAME omnimapper_${name})
  target_include_directories(omnimapper_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(omnimapper_${name} PUBLIC cxx_std_17)
  target_link_libraries(omnimapper_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  omnimapper_set_warnings(omnimapper_${name})
  install(TARGETS omnimapper_${name} EXPORT omnimapperTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# omnimapper_prefer_fast_blas(target): Debian's libceres3 depends on ATLAS,
# whose libf77blas would otherwise provide the dense kernels CHOLMOD's
# supernodal factorisation calls. Linking OpenBLAS into the executable puts it
# first in the dynamic linker's search order (docs/backend.md).
function(omnimapper_prefer_fast_blas target)
  if(OMNIMAPPER_OPENBLAS_LIBRARY)
    target_link_libraries(${target} PRIVATE "-Wl,--push-state,--no-as-needed"
                          "${OMNIMAPPER_OPENBLAS_LIBRARY}" "-Wl,--pop-state")
  endif()
endfunction()
