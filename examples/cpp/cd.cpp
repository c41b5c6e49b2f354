// SPDX-License-Identifier: MIT OR Apache-2.0
//
// cd.cpp: the C driver's contact-dynamics scene (examples/c/cd.c) from C++17, through a small
// RAII wrapper that owns the CD bed's memory (gb_cd_size()/gb_cd_align(), aligned operator
// new). Prints the same report as cd.c.
//
//   c++ -std=c++17 -O2 -Iinclude examples/cpp/cd.cpp target/release/libgranbed.a
//       -Wl,--gc-sections -o cd_cpp && ./cd_cpp [width] [theta_c] [seed] [disks] [steps]
#include <cinttypes>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "granbed.h"

namespace granbed {

/// Thrown for any status other than GB_STATUS_OK.
struct Error : std::runtime_error {
    GbStatus status;
    Error(GbStatus s, const char *what)
        : std::runtime_error(std::string(what) + ": " + gb_status_string(s)), status(s) {}
};

inline void check(GbStatus s, const char *what) {
    if (s != GB_STATUS_OK) throw Error(s, what);
}

/// A CD bed and the memory it lives in (aligned operator new). Move-only; the destructor
/// releases the bed (gb_cd_deinit) and its memory.
class CdBed {
public:
    /// A CD bed made from `def` and `cdef` with room for `deposited` disks on its base row and
    /// 3 N + 64 contacts.
    CdBed(const GbBedDef &def, const GbCdDef &cdef, std::size_t deposited) {
        std::size_t base = 0, bytes = 0;
        check(gb_bed_def_base_count(&def, &base), "gb_bed_def_base_count");
        const std::size_t cap = base + deposited;
        check(gb_cd_size(&def, &cdef, cap, 3 * cap + 64, &bytes), "gb_cd_size");
        align_ = gb_cd_align();
        mem_ = ::operator new(bytes, std::align_val_t(align_));
        GbCdBed *bed = nullptr;
        const GbStatus s = gb_cd_init(mem_, bytes, &def, &cdef, cap, 3 * cap + 64, 0, &bed);
        if (s != GB_STATUS_OK) {
            ::operator delete(mem_, std::align_val_t(align_));
            throw Error(s, "gb_cd_init");
        }
        bed_ = bed;
    }
    CdBed(CdBed &&o) noexcept
        : mem_(std::exchange(o.mem_, nullptr)), bed_(std::exchange(o.bed_, nullptr)),
          align_(o.align_) {}
    CdBed &operator=(CdBed &&) = delete;
    CdBed(const CdBed &) = delete;
    CdBed &operator=(const CdBed &) = delete;
    ~CdBed() {
        if (bed_ != nullptr && gb_cd_deinit(bed_) != GB_STATUS_OK) std::abort();  // a bug
        if (mem_ != nullptr) ::operator delete(mem_, std::align_val_t(align_));
    }

    GbRunSummary deposit(std::size_t n) {
        GbRunSummary s;
        check(gb_cd_deposit(bed_, n, &s), "gb_cd_deposit");
        return s;
    }
    GbStepStats step() {
        GbStepStats s;
        check(gb_cd_step(bed_, &s), "gb_cd_step");
        return s;
    }
    GbStepStats last_step() const {
        GbStepStats s;
        check(gb_cd_last_step(bed_, &s), "gb_cd_last_step");
        return s;
    }
    GbCdCounters counters() const {
        GbCdCounters c;
        check(gb_cd_counters(bed_, &c), "gb_cd_counters");
        return c;
    }
    /// The bed part, for the gb_bed_* readers.
    const GbBed *bed() const {
        const GbBed *b = nullptr;
        check(gb_cd_as_bed(bed_, &b), "gb_cd_as_bed");
        return b;
    }
    std::vector<GbContactForce> forces() const {
        std::size_t n = 0;
        check(gb_cd_forces(bed_, nullptr, 0, &n), "gb_cd_forces");
        std::vector<GbContactForce> v(n);
        check(gb_cd_forces(bed_, v.data(), v.size(), &n), "gb_cd_forces");
        return v;
    }
    std::vector<GbBody> bodies() const {
        std::size_t n = 0;
        check(gb_cd_bodies(bed_, nullptr, 0, &n), "gb_cd_bodies");
        std::vector<GbBody> v(n);
        check(gb_cd_bodies(bed_, v.data(), v.size(), &n), "gb_cd_bodies");
        return v;
    }
    std::vector<GbNetForce> net_forces() const {
        std::size_t n = 0;
        check(gb_cd_net_forces(bed_, nullptr, 0, &n), "gb_cd_net_forces");
        std::vector<GbNetForce> v(n);
        check(gb_cd_net_forces(bed_, v.data(), v.size(), &n), "gb_cd_net_forces");
        return v;
    }
    std::size_t force_bearing(double threshold) const {
        std::size_t n = 0;
        check(gb_cd_force_bearing(bed_, threshold, &n), "gb_cd_force_bearing");
        return n;
    }
    std::uint64_t hash() const {
        std::uint64_t h = 0;
        check(gb_cd_state_hash(bed_, &h), "gb_cd_state_hash");
        return h;
    }

private:
    void *mem_ = nullptr;
    GbCdBed *bed_ = nullptr;
    std::size_t align_ = 0;
};

}  // namespace granbed

int main(int argc, char **argv) try {
    GbBedDef def = gb_bed_def_default();
    GbMetricsDef mdef = gb_metrics_def_default();
    std::size_t disks = 30, steps = 10;
    def.width = 8;
    def.seed = 7;
    if (argc > 1) def.width = std::atof(argv[1]);
    if (argc > 2) def.theta_c_deg = std::atof(argv[2]);
    if (argc > 3) def.seed = std::strtoull(argv[3], nullptr, 10);
    if (argc > 4) disks = static_cast<std::size_t>(std::strtoull(argv[4], nullptr, 10));
    if (argc > 5) steps = static_cast<std::size_t>(std::strtoull(argv[5], nullptr, 10));
    mdef.band = GB_BAND_BOTTOM70;  // the standard band is empty in beds this thin

    granbed::CdBed bed(def, gb_cd_def_default(), disks);
    const GbRunSummary dep = bed.deposit(disks);
    for (std::size_t k = 0; k < steps; k++) bed.step();
    const GbStepStats last = bed.last_step();
    const GbCdCounters cnt = bed.counters();
    std::size_t len = 0;
    GbMetrics m;
    granbed::check(gb_bed_len(bed.bed(), &len), "gb_bed_len");
    granbed::check(gb_bed_measure(bed.bed(), &mdef, &m), "gb_bed_measure");
    const auto forces = bed.forces();
    const auto bodies = bed.bodies();
    const auto net = bed.net_forces();
    double sum_normal = 0, net_max = 0;
    for (const auto &f : forces) sum_normal += f.normal;
    for (std::size_t k = 0; k < net.size(); k++) {
        if (bodies[k].fixed) continue;
        for (double c : {net[k].fx, net[k].fy, net[k].torque})
            if (std::fabs(c) > net_max) net_max = std::fabs(c);
    }

    std::printf("granbed %s cd\n", gb_version());
    std::printf("scene width=%.9f theta_c=%.9f seed=%" PRIu64 " disks=%zu steps=%zu\n",
                def.width, def.theta_c_deg, def.seed, disks, steps);
    std::printf("deposit steps=%" PRIu64 " unconverged=%" PRIu64 " settle_cap_hits=%" PRIu64
                " disks=%" PRIu64 "\n",
                dep.steps, dep.unconverged_steps, dep.settle_cap_hits, dep.disks);
    if (m.band_valid)
        std::printf("bed len=%zu rho=%.9f\n", len, m.rho);
    else
        std::printf("bed len=%zu rho=none\n", len);
    std::printf("last contacts=%u active=%u rolling=%u converged=%u kinetic_energy=%.9f"
                " penetration_max=%.9f\n",
                last.contacts, last.active, last.rolling, last.converged, last.kinetic_energy,
                last.penetration_max);
    std::printf("forces count=%zu force_bearing=%zu sum_normal=%.9f net_max=%.9f\n",
                forces.size(), bed.force_bearing(1e-6), sum_normal, net_max);
    std::printf("counters steps=%" PRIu64 " sweeps=%" PRIu64 " unconverged=%" PRIu64
                " stalled=%" PRIu64 " speed_clamps=%" PRIu64 " settle_cap_hits=%" PRIu64
                " released=%" PRIu64 "\n",
                cnt.steps, cnt.sweeps, cnt.unconverged_steps, cnt.stalled_steps,
                cnt.speed_clamps, cnt.settle_cap_hits, cnt.released);
    std::printf("hash=0x%016" PRIX64 "\n", bed.hash());
    return 0;
} catch (const std::exception &e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
}
