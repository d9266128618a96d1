# Image files, comparison, SSIM. Only the module in oiio/ links OpenImageIO: image.cpp loads it
# with dlopen on the first image read or write, so that starting a process does not load the
# ~260 libraries OpenImageIO depends on (see oiio/oiio_module.h).
rayfarm_add_library(image DEPS rayfarm::util rayfarm::geometry ${CMAKE_DL_LIBS})
add_subdirectory(oiio)
# Whatever links the image library gets the module built too.
add_dependencies(rayfarm_image rayfarm_image_oiio)

# The tests inspect written files with OpenImageIO itself, and load the module by its path.
target_link_libraries(image_test PRIVATE PkgConfig::OIIO)
target_compile_definitions(image_test PRIVATE
                           RAYFARM_IMAGE_MODULE_PATH="$<TARGET_FILE:rayfarm_image_oiio>")

# The point of the module, a property of the build that a stray PkgConfig::OIIO would undo:
# the programs must not have OpenImageIO among their NEEDED libraries.
add_test(NAME image_programs_do_not_link_openimageio
         COMMAND sh -c "out=$(readelf -d \"$@\") && echo \"$out\" | grep -q NEEDED && \
                        ! echo \"$out\" | grep -i 'NEEDED.*OpenImageIO'" sh
                 $<TARGET_FILE:rayfarm> $<TARGET_FILE:rayfarm-worker>)
set_tests_properties(image_programs_do_not_link_openimageio PROPERTIES LABELS "image")
