// shade's metaball gather (eq. 6, normalised), shared by shade.comp and shade_fluence.comp: the
// radiance of the surface voxels around vertex x, weighted by k = exp(-2 r / (sqrt3 h)), the 3x3x3
// block first and the 5x5x5 block if it holds no surface voxel. The includer declares the uniform
// `grid` (GridParams), defines SHADE_RADIANCE (the radiance texel buffer, its sign bit marking the
// voxels that are not surface voxels) and SHADE_RGB (three channels, else one).
//
// lavapipe runs both sides of every branch, so the 3x3x3 block is unrolled straight-line code
// with clamped indices and a validity flag instead of bounds checks, and the rare 5x5x5 fallback
// is a loop that no lane enters unless some vertex needs it.

void gather(ivec3 p, bool inside, vec3 x, float kernelScale, uint count, inout vec3 sum, inout float weight) {
    ivec3 q = clamp(p, ivec3(0), grid.dims.xyz - 1);
    uint v = voxelIndex(q, grid.dims.xyz);
    vec3 L = vec3(imageLoad(SHADE_RADIANCE, int(v)).x);
    bool surface = inside && (floatBitsToUint(L.x) & STEPMAP_RADIANCE_NOT_SURFACE) == 0u;
    float k = surface ? exp(kernelScale * distance(voxelCentre(q, grid), x)) : 0.0;
    if (SHADE_RGB) {
        L.y = imageLoad(SHADE_RADIANCE, int(count + v)).x;
        L.z = imageLoad(SHADE_RADIANCE, int(2u * count + v)).x;
    }
    if (surface) {
        sum += L * k;
        weight += k;
    }
}

bool insideOnAxis(int i, int n) { return i >= 0 && i < n; }

// The kernel-weighted radiance at x into `shaded`; false (and 0) if no surface voxel is near.
bool shadeGather(vec3 x, out vec3 shaded) {
    ivec3 dims = grid.dims.xyz;
    uint count = uint(dims.x * dims.y * dims.z);
    precise vec3 f = (x - grid.origin.xyz) * grid.steps.w;
    ivec3 home = clamp(ivec3(floor(f)), ivec3(0), dims - 1);
    float kernelScale = -2.0 / (1.7320508 * grid.origin.w);
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    [[unroll]] for (int dz = -1; dz <= 1; ++dz) {
        bool insideZ = insideOnAxis(home.z + dz, dims.z);
        [[unroll]] for (int dy = -1; dy <= 1; ++dy) {
            bool insideYZ = insideZ && insideOnAxis(home.y + dy, dims.y);
            [[unroll]] for (int dx = -1; dx <= 1; ++dx) {
                gather(home + ivec3(dx, dy, dz), insideYZ && insideOnAxis(home.x + dx, dims.x), x, kernelScale, count,
                       sum, weight);
            }
        }
    }
    // The 5x5x5 block (its inner 27 voxels hold no surface voxel, so they add nothing).
    bool wide = weight == 0.0;
    for (int dz = -2; dz <= 2 && wide; ++dz)
        for (int dy = -2; dy <= 2; ++dy)
            for (int dx = -2; dx <= 2; ++dx) {
                ivec3 p = home + ivec3(dx, dy, dz);
                gather(p, all(greaterThanEqual(p, ivec3(0))) && all(lessThan(p, dims)), x, kernelScale, count, sum, weight);
            }
    shaded = weight > 0.0 ? sum / weight : vec3(0.0);
    return weight > 0.0;
}
