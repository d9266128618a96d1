#pragma once

#include <cstdint>
#include <string>

namespace rayfarm::farm {

// The version of proto/rayfarm.proto as spoken on the wire. A coordinator refuses a worker
// of another version (both are named in the refusal); bump it on any incompatible change.
// Version 2: the (render, tile, attempt) triple became one TileKey message.
// Version 3: RenderSettings may carry adaptive sampling, which a version 2 worker would ignore
// and so render another image.
inline constexpr uint32_t kProtocolVersion = 3;

// The build a peer runs (the git revision CMake saw). Two builds of different sources may
// round differently and break bit-identical assembly, so a mismatch is warned about.
std::string BuildId();

// Which code the C library runs its math functions with on this machine: "fma" where the CPU
// has FMA and AVX2 (glibc then picks its FMA variants, powf's among them), else "sse2";
// "generic" off x86-64. The variants round differently in rare cases (powf: one result in 84
// million, deploy/README.md), so a farm of mixed variants is warned about, as for builds.
std::string MathVariant();

// This machine's host name, for logs and stats ("unknown" if it cannot be read).
std::string HostName();

}  // namespace rayfarm::farm
