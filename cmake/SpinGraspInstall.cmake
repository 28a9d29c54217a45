# cmake --install <build> --prefix P: the executables into P/bin, and what they and the deploy
# scripts read into P/share/spingrasp laid out as in the repository (scenarios/, grids/, deploy/), where
# the executables look beside their bin/ (runtime/data_files.h) and the scripts from their own folder.
# Included last by the top-level CMakeLists.txt, once every target exists.
include(GNUInstallDirs)
set(SPINGRASP_INSTALL_DATA_DIR "${CMAKE_INSTALL_DATADIR}/spingrasp")

set(spingrasp_installed_executables
  spingrasp spingrasp-coordinator spingrasp-worker spingrasp-status spingrasp-table
  spingrasp-daemon spingrasp-plan spingrasp-evaluate spingrasp-plot spingrasp-c-client)
foreach(exe ${spingrasp_installed_executables})
  if(TARGET ${exe})
    install(TARGETS ${exe} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()

install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios ${PROJECT_SOURCE_DIR}/grids
        DESTINATION ${SPINGRASP_INSTALL_DATA_DIR})
install(FILES
  ${PROJECT_SOURCE_DIR}/deploy/cyclonedds-loopback.xml
  ${PROJECT_SOURCE_DIR}/deploy/cyclonedds-cluster.xml
  ${PROJECT_SOURCE_DIR}/deploy/cyclonedds-secure.xml
  ${PROJECT_SOURCE_DIR}/deploy/README.md
  DESTINATION ${SPINGRASP_INSTALL_DATA_DIR}/deploy)
install(PROGRAMS
  ${PROJECT_SOURCE_DIR}/deploy/run-local.sh
  ${PROJECT_SOURCE_DIR}/deploy/evaluate-local.sh
  ${PROJECT_SOURCE_DIR}/deploy/make-security.sh
  ${PROJECT_SOURCE_DIR}/deploy/check-skips.sh
  DESTINATION ${SPINGRASP_INSTALL_DATA_DIR}/deploy)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/systemd DESTINATION ${SPINGRASP_INSTALL_DATA_DIR}/deploy)

# sbatch runs a copy of the script from Slurm's spool, so the installed script cannot find its tree
# from its own path: the prefix given at install time is written into it.
install(CODE "set(spingrasp_slurm_source \"${PROJECT_SOURCE_DIR}/deploy/spingrasp.slurm\")
  set(spingrasp_slurm_target \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${SPINGRASP_INSTALL_DATA_DIR}/deploy/spingrasp.slurm\")
  file(READ \"\${spingrasp_slurm_source}\" text)
  string(REPLACE \"installed_prefix=\\\"\\\"\" \"installed_prefix=\\\"\${CMAKE_INSTALL_PREFIX}\\\"\" text \"\${text}\")
  message(STATUS \"Installing: \${spingrasp_slurm_target}\")
  file(WRITE \"\${spingrasp_slurm_target}\" \"\${text}\")
  file(CHMOD \"\${spingrasp_slurm_target}\" PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
       WORLD_READ WORLD_EXECUTE)")

# A Debian package of the same tree: cpack -G DEB --config build/CPackConfig.cmake (in /opt/spingrasp;
# the library packages it needs are found by dpkg-shlibdeps). DESTDIR staging, so that the prefix
# written into the Slurm script is the package's, not the staging folder's.
set(CPACK_PACKAGE_NAME spingrasp)
set(CPACK_PACKAGE_VENDOR "SpinGrasp")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Trajectories for a free-flying robot grasping a spinning satellite: table service over DDS, planning daemon")
set(CPACK_PACKAGING_INSTALL_PREFIX /opt/spingrasp)
set(CPACK_INSTALL_PREFIX /opt/spingrasp)  # the prefix with CPACK_SET_DESTDIR
set(CPACK_SET_DESTDIR ON)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "SpinGrasp maintainers")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_GENERATOR DEB)
include(CPack)
