# The scene description, the SDL and NFF parsers, OBJ loading, the SDL writer, and the building
# of a render::World from a parsed scene (textures decoded through rayfarm::image): the arrow
# runs scene -> render.
rayfarm_add_library(scene DEPS rayfarm::settings rayfarm::render rayfarm::image rayfarm::util rayfarm::geometry
                    tinyobjloader::tinyobjloader)
