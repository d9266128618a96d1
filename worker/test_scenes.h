#pragma once

#include <string>

#include "common/farm/bundle.h"

namespace rayfarm::worker::testing {

// A scene small enough to build and render in a blink: a lit red sphere.
inline farm::SceneBundle SphereBundle() {
    farm::SceneBundle bundle;
    bundle.mainFile = "sphere.sdl";
    bundle.files[bundle.mainFile] =
        "camera { eye 0 1 5  look_at 0 0 0 }\n"
        "material red { kd 0.8 0.1 0.1  ks 0.5  phong 50 }\n"
        "light { center 3 5 4  radius 0.6  color 1 1 1  intensity 0.8 }\n"
        "sphere { center 0 0 0  radius 1  material red }\n";
    return bundle;
}

// A scene whose texture is not in the bundle: it cannot be loaded.
inline farm::SceneBundle MissingTextureBundle() {
    farm::SceneBundle bundle;
    bundle.mainFile = "broken.sdl";
    bundle.files[bundle.mainFile] =
        "camera { eye 0 1 5  look_at 0 0 0 }\n"
        "material wood { texture \"missing-wood.png\" }\n"
        "sphere { center 0 0 0  radius 1  material wood }\n";
    return bundle;
}

}  // namespace rayfarm::worker::testing
