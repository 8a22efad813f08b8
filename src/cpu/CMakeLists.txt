add_library(volren_cpu SHARED raycaster.cpp raycaster_data.cpp preclassification.cpp macrocells.cpp light_volume.cpp
            sampling_pilot.cpp packet_march.cpp)
# The packet kernel is bit-identical to the scalar one only if no multiply-add is fused (packet_march.cpp).
set_source_files_properties(packet_march.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
add_library(volren::cpu ALIAS volren_cpu)
set_target_properties(volren_cpu PROPERTIES OUTPUT_NAME volren_cpu EXPORT_NAME cpu)
target_link_libraries(volren_cpu PUBLIC volren::core PRIVATE volren_warnings TBB::tbb hwy::hwy)
# parallel.h; and this folder, where Highway's foreach_target.h re-includes packet_march.cpp once per target.
target_include_directories(volren_cpu PRIVATE ${PROJECT_SOURCE_DIR}/src/core ${CMAKE_CURRENT_SOURCE_DIR})
if(VOLREN_STD_THREADS)
  target_compile_definitions(volren_cpu PRIVATE VOLREN_STD_THREADS=1)
endif()
install(TARGETS volren_cpu EXPORT volrenTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/volren/cpu DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/volren)
