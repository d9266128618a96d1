# Shapes, BVH, textures, camera, sampler, filter, integrator, tiles and their assembly. The
# tracer knows no scene format: it does not link rayfarm::scene, which builds worlds for it.
rayfarm_add_library(render DEPS rayfarm::settings rayfarm::image rayfarm::util rayfarm::geometry)
# The tracer's hot loops. -O3 and -fno-math-errno change no value (nothing reads errno after a
# math function; without it a square root is the one correctly rounded instruction, which -O3
# may then vectorise, as for a pixel's camera rays), so images stay bit for bit the same; they
# buy 2-7% on the SPD scenes (bench/NOTES.md, change 28). The rest of the project keeps -O2.
# At -O3, GCC 12 warns falsely of overlapping copies inside libstdc++'s string concatenation
# (-Wrestrict, with sizes near 2^63), so that warning is off here.
target_compile_options(rayfarm_render PRIVATE $<$<CONFIG:Release>:-O3 -fno-math-errno>
                       $<$<AND:$<CONFIG:Release>,$<CXX_COMPILER_ID:GNU>>:-Wno-restrict>)
