# `cmake --install` exports the assistopt:: targets with a package config, so a
# consumer writes find_package(assistopt CONFIG REQUIRED) and links assistopt::core.
include(CMakePackageConfigHelpers)
include(GNUInstallDirs)

get_property(assistopt_export_targets GLOBAL PROPERTY ASSISTOPT_EXPORT_TARGETS)
install(TARGETS assistopt_core ${assistopt_export_targets}
  EXPORT assistoptTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION include)
install(EXPORT assistoptTargets NAMESPACE assistopt:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/assistopt)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/assistoptConfig.cmake.in
  ${PROJECT_BINARY_DIR}/assistoptConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/assistopt)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/assistoptConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/assistoptConfig.cmake ${PROJECT_BINARY_DIR}/assistoptConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/assistopt)
