# `cmake --install BUILD --prefix P`: the public headers, libwristcompass.so,
# the CLI, the default model, a CMake package (find_package(WristCompass),
# target WristCompass::wristcompass) and a pkg-config file (wristcompass.pc).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS wristcompass LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/wristcompass
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_SOURCE_DIR}/models/default.wcm
        DESTINATION ${CMAKE_INSTALL_DATADIR}/wristcompass)
if(TARGET wristcompass_cli)
  install(TARGETS wristcompass_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # The installed CLI finds the installed library beside it.
  file(RELATIVE_PATH _lib_from_bin ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
  set_target_properties(wristcompass_cli PROPERTIES INSTALL_RPATH "$ORIGIN/${_lib_from_bin}")
endif()

set(_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/WristCompass)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/WristCompassConfig.cmake.in
  ${CMAKE_BINARY_DIR}/WristCompassConfig.cmake
  INSTALL_DESTINATION ${_cmake_dir}
  PATH_VARS CMAKE_INSTALL_LIBDIR CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/WristCompassConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/WristCompassConfig.cmake
              ${CMAKE_BINARY_DIR}/WristCompassConfigVersion.cmake
        DESTINATION ${_cmake_dir})
# The .pc file locates the prefix from its own folder, so that
# `cmake --install --prefix` anywhere gives a working file.
file(RELATIVE_PATH WC_PREFIX_FROM_PC ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
configure_file(${PROJECT_SOURCE_DIR}/cmake/wristcompass.pc.in
               ${CMAKE_BINARY_DIR}/wristcompass.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/wristcompass.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The installed library finds the installed default model relative to itself.
file(RELATIVE_PATH _model_from_lib ${CMAKE_INSTALL_FULL_LIBDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/wristcompass/default.wcm)
set_property(SOURCE ${PROJECT_SOURCE_DIR}/src/model/default_model.cc
  DIRECTORY ${PROJECT_SOURCE_DIR}/src/model APPEND PROPERTY
  COMPILE_DEFINITIONS WC_MODEL_FROM_LIBDIR="${_model_from_lib}")
