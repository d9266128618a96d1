#include "common/scene/sdl_writer.h"

#include <charconv>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace rayfarm::scene {
namespace {

bool IsIdentifier(std::string_view name) {
    auto letter = [](char c) {
        return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
    };
    if (name.empty() || !letter(name[0])) return false;
    for (char c : name) {
        if (!letter(c) && !(c >= '0' && c <= '9') && c != '-') return false;
    }
    return true;
}

// Whether `m` is indistinguishable from the SDL parser's built-in `default` material.
bool IsBuiltInDefault(const Material& m) {
    const Material d;
    return m.name == "default" && m.ka == d.ka && m.kd == d.kd && m.ks == d.ks &&
           m.phongExponent == d.phongExponent && m.reflectivity == d.reflectivity &&
           m.transparency == d.transparency && m.ior == d.ior && m.gloss == d.gloss &&
           m.translucency == d.translucency && m.twoSided == d.twoSided && !m.texture;
}

// Text is gathered in one string and written once: a 10,000-triangle mesh is ~2 MB of SDL,
// and per-number stream insertions would dominate the conversion.
class Writer {
public:
    explicit Writer(const Scene& scene) : scene_(scene) {}

    void Write(std::ostream& out) {
        text_ += "# SDL written by rayfarm";
        if (!scene_.sourceName.empty()) {
            text_ += " from ";
            text_ += scene_.sourceName;
        }
        text_ += "\n\n";
        WriteCamera();
        WriteImage();
        text_ += "background";
        Numbers(scene_.background);
        text_ += "\nambient";
        Numbers(scene_.ambient);
        text_ += "\n\n";
        WriteMaterials();
        for (const Light& light : scene_.lights) {
            // Ip = color * intensity: writing Ip as the colour with intensity 1 is exact.
            Open("light");
            Field("center", light.center);
            Field("radius", light.radius);
            Field("color", light.intensity);
            Field("intensity", 1.0);
            Close();
        }
        for (const Sphere& sphere : scene_.spheres) {
            Open("sphere");
            Field("center", sphere.center);
            Field("radius", sphere.radius);
            MaterialRef(sphere.material);
            Close();
        }
        for (const Plane& plane : scene_.planes) {
            Open("plane");
            Field("point", plane.point);
            Field("normal", plane.normal);
            Field("u_axis", plane.uAxis);
            MaterialRef(plane.material);
            Close();
        }
        for (const Mesh& mesh : scene_.meshes) WriteMesh(mesh);
        for (const Cone& cone : scene_.cones) {
            Open("cone");
            Field("base", cone.base);
            Field("base_radius", cone.baseRadius);
            Field("apex", cone.apex);
            Field("apex_radius", cone.apexRadius);
            MaterialRef(cone.material);
            Close();
        }
        out.write(text_.data(), std::streamsize(text_.size()));
    }

private:
    // The shortest decimal that reads back as the same double (std::to_chars guarantees
    // the round trip), e.g. 0.272166 stays "0.272166" rather than 17 digits of noise.
    void Number(double value) {
        char buffer[32];
        auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
        text_.append(buffer, end);
    }
    void Numbers(const Vec3d& v) {
        for (int i = 0; i < 3; ++i) {
            text_ += ' ';
            Number(v[i]);
        }
    }
    void Numbers(const Vec2d& v) {
        for (int i = 0; i < 2; ++i) {
            text_ += ' ';
            Number(v[i]);
        }
    }
    // `keyword {` ... ` }`: one block a line.
    void Open(const char* keyword) {
        text_ += keyword;
        text_ += " {";
    }
    void Close() { text_ += " }\n"; }
    // ` key value`: one parameter of a block.
    template <typename Value>
    void Field(const char* key, const Value& value) {
        text_ += ' ';
        text_ += key;
        if constexpr (std::is_arithmetic_v<Value>) {
            text_ += ' ';
            Number(double(value));
        } else {
            Numbers(value);
        }
    }
    // A colour parameter: one number for grey, three otherwise.
    void Color(const char* key, const Vec3d& c) {
        text_ += ' ';
        text_ += key;
        if (c.x == c.y && c.y == c.z) {
            text_ += ' ';
            Number(c.x);
        } else {
            Numbers(c);
        }
    }
    void Quoted(std::string_view s) {
        text_ += '"';
        for (char c : s) {
            if (c == '"' || c == '\\') text_ += '\\';
            text_ += c;
        }
        text_ += '"';
    }

    void WriteCamera() {
        const Camera& camera = scene_.camera;
        Open("camera");
        Field("eye", camera.eye);
        Field("look_at", camera.lookAt);
        Field("up", camera.up);
        Field("fov", camera.verticalFovDegrees);
        Close();
    }

    void WriteImage() {
        const ImageSettings& image = scene_.image;
        const std::pair<const char*, const std::optional<int>*> fields[] = {
            {"width", &image.width},
            {"height", &image.height},
            {"samples", &image.samples},
            {"max_depth", &image.maxDepth},
            {"light_samples", &image.lightSamples}};
        std::string body;
        for (const auto& [key, value] : fields) {
            if (!value->has_value()) continue;
            body += ' ';
            body += key;
            body += ' ';
            body += std::to_string(**value);
        }
        if (body.empty()) return;  // every field is optional; an empty block says nothing
        text_ += "image {";
        text_ += body;
        text_ += " }\n";
    }

    void WriteMaterials() {
        std::set<std::string> used{"default"};
        names_.resize(scene_.materials.size());
        for (size_t i = 0; i < scene_.materials.size(); ++i) {
            const Material& m = scene_.materials[i];
            if (IsBuiltInDefault(m)) {
                names_[i] = "default";  // the parser's own; it may not be redefined
                continue;
            }
            std::string name = m.name;
            if (!IsIdentifier(name) || used.count(name) != 0) {
                name = "m" + std::to_string(i);
                while (used.count(name) != 0) name += "_";
            }
            used.insert(name);
            names_[i] = name;

            text_ += "material ";
            text_ += name;
            text_ += " {";
            Color("ka", m.ka);
            Color("kd", m.kd);
            Color("ks", m.ks);
            Field("phong", m.phongExponent);
            Color("reflect", m.reflectivity);
            Color("transparency", m.transparency);
            Field("ior", m.ior);
            Field("gloss", m.gloss);
            Field("translucency", m.translucency);
            text_ += m.twoSided ? " two_sided true" : " two_sided false";
            if (m.texture) {
                text_ += " texture ";
                Quoted(m.texture->path);
                text_ += m.texture->wrap == TextureWrap::kClamp ? " texture_wrap clamp"
                                                                : " texture_wrap repeat";
                Field("texture_scale", m.texture->scale);
                Field("texture_offset", m.texture->offset);
            }
            text_ += " }\n";
        }
        text_ += '\n';
    }

    void MaterialRef(uint32_t material) {
        // The parser validated every reference; an index past the table would be a bug
        // upstream, written as the built-in material rather than as broken SDL.
        text_ += " material ";
        text_ += material < names_.size() ? names_[material] : std::string("default");
    }

    void WriteMesh(const Mesh& mesh) {
        const bool hasNormals = mesh.normals.size() == mesh.positions.size();
        const bool hasUvs = mesh.uvs.size() == mesh.positions.size();
        for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
            const uint32_t corners[3] = {mesh.indices[t], mesh.indices[t + 1], mesh.indices[t + 2]};
            Open("triangle");
            text_ += " vertices";
            for (uint32_t c : corners) Numbers(mesh.positions[c]);
            if (hasNormals) {
                text_ += " normals";
                for (uint32_t c : corners) Numbers(mesh.normals[c]);
            }
            if (hasUvs) {
                text_ += " uvs";
                for (uint32_t c : corners) Numbers(mesh.uvs[c]);
            }
            MaterialRef(mesh.material);
            Close();
        }
    }

    const Scene& scene_;
    std::string text_;
    std::vector<std::string> names_;  // the SDL name of each material, by index
};

}  // namespace

void WriteSdl(const Scene& scene, std::ostream& out) { Writer(scene).Write(out); }

}  // namespace rayfarm::scene
