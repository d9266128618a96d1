#pragma once

namespace rayfarm::render {

// What an integrator built with an observer (IntegratorOf<Observer>, integrator.h) reports,
// ray by ray, for `rayfarm trace`. The renderer's own integrator is IntegratorOf<NoRayObserver>:
// every report is behind `if constexpr`, so it compiles to the very code it had before there
// were observers, allocating, locking and branching on nothing more.
//
// The calls, in the order the integrator traces (RayTree, ray_tree.h, is the one observer):
//   BeginSample(s)                       before camera sample s of the pixel is shaded
//   OpenRay(kind, depth, ray, weight)    a camera, reflected or refracted ray is traced;
//                                        `weight` multiplies what it brings back
//   RayHit(hit) or RayMissed()           its nearest hit, or none (the background)
//   ShadowRay(...)                       a shadow ray from the open ray's surface to a light
//   Shaded(texel, material, local)       the open ray's surface colour before its children
//   CloseRay(radiance)                   what the open ray brought back, its children included
//   EndSample(traced, stored)            the sample's colour, and what the image stores of it
struct NoRayObserver {};

}  // namespace rayfarm::render
