// The renderer's host side of deformation: the grid's capacity for an animation, the deform
// pass's parameters at a time t, and the same frame computed on the CPU (the reference path).
#pragma once

#include "core/error.h"
#include "core/grid.h"
#include "core/mesh.h"
#include "deform_shared.h"
#include "reference/deform.h"
#include "scene/animation.h"

namespace stepmap {

struct DeformFrame {
    DeformSettings settings;
    bool animated = false; // glTF skin / morph targets (else a procedural deformer)
    Bounds rest;           // the mesh's rest bounds (procedural deformers are defined on them)
    // The grid's capacity: the voxel size and dims that hold the mesh in every pose of the
    // deformation; its origin is the lattice anchor (the grid around the rest pose).
    GridSpec window;
    // Where the mesh goes: the union of the sampled poses' bounds, grown by the grid's padding and
    // margin (the draw's back-face culling asks whether the camera is outside all of it).
    Bounds reach;
};

// Fits the capacity grid for `settings` on `mesh` at resolution N: the deformation is sampled at
// 64 times over one period (and at every keyframe of a glTF animation); the voxel size is the
// largest longest side over those poses divided by N; every axis gets the largest extent, one
// voxel of padding on each side and `marginVoxels` more for poses between the samples.
Expected<DeformFrame> makeDeformFrame(const Mesh& mesh, const DeformSettings& settings, int N, int marginVoxels);

// The deform pass's parameters at `seconds` (window fields included) and, when animated, the pose.
shader::DeformParams deformParamsAt(const DeformFrame& frame, const Mesh& mesh, double seconds, Pose* pose);

// The frame at `seconds` on the CPU (reference::deformProcedural / deformAnimated).
reference::DeformedMesh deformOnCpu(const DeformFrame& frame, const Mesh& mesh, double seconds, bool withNormals = true);

} // namespace stepmap
