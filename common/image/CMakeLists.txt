# Image files, comparison, SSIM. Only the module in oiio/ links OpenImageIO: image.cpp loads it
# with dlopen on the first image read or non-PNG write, so that starting a process does not
# load the ~260 libraries OpenImageIO depends on (see oiio/oiio_module.h).
rayfarm_add_library(image DEPS rayfarm::util rayfarm::geometry ${CMAKE_DL_LIBS})
# PNG, the usual output, is written with libpng directly (png_writer.cpp): one small library
# instead of OpenImageIO's 260 at the end of every render.
target_link_libraries(rayfarm_image PRIVATE PNG::PNG)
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

# What png_writer.cpp is for, end to end: a render to PNG succeeds with no image module to
# load (the same render to .tif fails, so the override does take effect).
add_test(NAME image_png_render_needs_no_module
         COMMAND sh -c "RAYFARM_IMAGE_MODULE=/nonexistent/module.so \"$1\" render \"$2\" -q \
                        -o \"$3/no-module.png\" --width 16 --height 12 --spp 1 --threads 1 && \
                        test -s \"$3/no-module.png\" && rm \"$3/no-module.png\" && \
                        ! RAYFARM_IMAGE_MODULE=/nonexistent/module.so \"$1\" render \"$2\" -q \
                        -o \"$3/no-module.tif\" --width 16 --height 12 --spp 1 --threads 1 \
                        2>/dev/null" sh
                 $<TARGET_FILE:rayfarm> ${CMAKE_SOURCE_DIR}/scenes/features/point_light.sdl
                 ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(image_png_render_needs_no_module PROPERTIES LABELS "image")
