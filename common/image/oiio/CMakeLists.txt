# The OpenImageIO half of common/image, a module loaded at run time (never linked): image.cpp
# finds it as librayfarm_image_oiio.so through the executables' RUNPATH $ORIGIN/../lib, hence
# build/lib/ here and lib/ beside bin/ once installed.
add_library(rayfarm_image_oiio MODULE oiio_module.cpp description_metadata.cpp)
target_include_directories(rayfarm_image_oiio PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(rayfarm_image_oiio PRIVATE PkgConfig::OIIO rayfarm::warnings)
# One exported symbol (the entry point) keeps the module's own relocations few; --no-undefined
# turns a missing library into a link error instead of a dlopen failure.
set_target_properties(rayfarm_image_oiio PROPERTIES
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_options(rayfarm_image_oiio PRIVATE -Wl,--no-undefined)

# The packing of our metadata for TIFF and JPEG, on its own (image_test covers the
# files it ends up in).
rayfarm_add_test(image_description_metadata_test
                 SOURCES description_metadata_test.cpp description_metadata.cpp LABELS "image")
target_include_directories(image_description_metadata_test PRIVATE ${CMAKE_SOURCE_DIR})
