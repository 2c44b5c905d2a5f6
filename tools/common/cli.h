// Parsing of command-line values, shared by stepmap-render, stepmap-bench and stepmap-viewer, so
// every program accepts and rejects the same spellings ("12", "0.5", "640x480").
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/material.h"

namespace stepmap::cli {

// The whole of `s` as a base-10 integer in [-1e9, 1e9]. False when `s` is empty, has anything after
// the number, or is out of that range; `out` is then unchanged.
inline bool parseInt(const std::string& s, int& out) {
    if (s.empty()) return false;
    char* end = nullptr;
    errno = 0;
    long v = std::strtol(s.c_str(), &end, 10);
    if (*end || errno == ERANGE || v < -1000000000L || v > 1000000000L) return false;
    out = int(v);
    return true;
}

// The whole of `s` as a float (strtof syntax: "0.5", "1e-3", "inf"). False when `s` is empty or has
// anything after the number; `out` is then unchanged. Range checks are the caller's.
inline bool parseFloat(const std::string& s, float& out) {
    if (s.empty()) return false;
    char* end = nullptr;
    float v = std::strtof(s.c_str(), &end);
    if (*end) return false;
    out = v;
    return true;
}

// "WxH": two integers separated by 'x' and nothing after them. False otherwise; the values are not
// range-checked (the caller says which sizes it accepts).
inline bool parseSize(const std::string& s, int& width, int& height) {
    int w = 0, h = 0;
    char extra = 0;
    if (std::sscanf(s.c_str(), "%dx%d%c", &w, &h, &extra) != 2) return false;
    width = w;
    height = h;
    return true;
}

// A three-way choice of RenderOptions: `zero` (the default) -> 0, `one` -> 1, "auto" (the renderer
// chooses) -> -1. False for anything else; `out` is then unchanged.
inline bool parseChoice(const std::string& s, const char* zero, const char* one, int& out) {
    if (s == zero) out = 0;
    else if (s == one) out = 1;
    else if (s == "auto") out = -1;
    else return false;
    return true;
}

// --vertex-lighting: "off" (every pixel lit, the default), "on" (every vertex) or "auto" (per
// vertex on a CPU device when the triangles are a few pixels on screen): RenderOptions::vertexLighting.
inline bool parseVertexLighting(const std::string& s, int& out) { return parseChoice(s, "off", "on", out); }

// --lit-mesh and --draw-mesh: "full" (the mesh's own triangles, the default), "simplified" or
// "auto": RenderOptions::litMesh and RenderOptions::drawMesh.
inline bool parseMeshChoice(const std::string& s, int& out) { return parseChoice(s, "full", "simplified", out); }

// --fluence-terms: "all", "none" or a comma-separated list of "unscattered", "single" and "exit"
// (the fluence method's near-surface terms, stepmap::parseFluenceTerms). False for anything else;
// the flags are then unchanged.
inline bool parseFluenceTerms(const std::string& s, bool& unscattered, bool& single, bool& exit) {
    PropagationSettings p;
    if (!stepmap::parseFluenceTerms(s, p)) return false;
    unscattered = p.unscattered;
    single = p.singleScattering;
    exit = p.directionalExit;
    return true;
}

} // namespace stepmap::cli
