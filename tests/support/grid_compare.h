// GPU grid vs CPU reference grid with reference.h's tolerances, for the tests of the method
// variants (lights, soft-min, per-light step maps): solid and surface equal, a to 1e-5 absolute,
// w to 1e-4 relative below the cutoff depth (at or past it on both sides elsewhere), voxel and
// vertex radiance to 1e-4 relative or 1e-6 absolute. Reports the count and the first offenders.
#pragma once

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "reference/reference.h"

namespace stepmap::test {

class Mismatches {
  public:
    explicit Mismatches(const char* field) : field_(field) {}
    void add(size_t i, double gpu, double cpu) {
        if (count_++ < 5) {
            std::ostringstream s;
            s.precision(9);
            s << "  " << field_ << "[" << i << "]: gpu " << gpu << " cpu " << cpu << "\n";
            first_ += s.str();
        }
    }
    void expectNone() const {
        EXPECT_EQ(count_, 0u) << field_ << ": " << count_ << " value(s) out of tolerance:\n" << first_;
    }

  private:
    const char* field_;
    size_t count_ = 0;
    std::string first_;
};

// |gpu - cpu| <= rel |cpu| or <= abs; non-finite values must be equal.
inline bool closeEnough(double gpu, double cpu, double rel, double abs) {
    if (!std::isfinite(gpu) || !std::isfinite(cpu)) return gpu == cpu;
    double d = std::fabs(gpu - cpu);
    return d <= rel * std::fabs(cpu) || d <= abs;
}

// wAbsolute: an absolute floor for w as well (soft-min: s = m - tau ln(sum) cancels to near 0
// next to sources, where 1e-4 relative is below float rounding of terms of size 1).
inline void expectGridsMatch(const reference::VoxelGrid& gpu, const reference::VoxelGrid& cpu,
                             float cutoffDepth, double wAbsolute = 0.0) {
    ASSERT_EQ(gpu.spec.dims, cpu.spec.dims);
    ASSERT_EQ(gpu.channels, cpu.channels);
    ASSERT_EQ(gpu.w.size(), cpu.w.size());
    ASSERT_EQ(gpu.a.size(), cpu.a.size());
    Mismatches solid("solid"), surface("surface"), a("a"), w("w"), radiance("radiance");
    for (size_t v = 0; v < cpu.solid.size(); ++v) {
        if (gpu.solid[v] != cpu.solid[v]) solid.add(v, gpu.solid[v], cpu.solid[v]);
        if (gpu.surface[v] != cpu.surface[v]) surface.add(v, gpu.surface[v], cpu.surface[v]);
        if (!closeEnough(gpu.a[v], cpu.a[v], 0.0, 1e-5)) a.add(v, gpu.a[v], cpu.a[v]);
    }
    for (size_t i = 0; i < cpu.w.size(); ++i) {
        if (cpu.w[i] < cutoffDepth) {
            if (!closeEnough(gpu.w[i], cpu.w[i], 1e-4, wAbsolute)) w.add(i, gpu.w[i], cpu.w[i]);
        } else if (!(gpu.w[i] >= cutoffDepth)) {
            w.add(i, gpu.w[i], cpu.w[i]);
        }
    }
    // Several step maps: w holds every map, radiance their sum (fewer values).
    EXPECT_EQ(gpu.radiance.size(), cpu.radiance.size());
    for (size_t i = 0; i < cpu.radiance.size() && i < gpu.radiance.size(); ++i) {
        if (!closeEnough(gpu.radiance[i], cpu.radiance[i], 1e-4, 1e-6))
            radiance.add(i, gpu.radiance[i], cpu.radiance[i]);
    }
    for (const Mismatches* m : {&solid, &surface, &a, &w, &radiance})
        m->expectNone();
}

inline void expectVertexRadianceMatch(const std::vector<float>& gpu, const std::vector<float>& cpu) {
    ASSERT_EQ(gpu.size(), cpu.size());
    Mismatches m("vertex radiance");
    for (size_t i = 0; i < cpu.size(); ++i)
        if (!std::isfinite(gpu[i]) || !closeEnough(gpu[i], cpu[i], 1e-4, 1e-6)) m.add(i, gpu[i], cpu[i]);
    m.expectNone();
}

} // namespace stepmap::test
