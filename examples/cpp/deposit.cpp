// SPDX-License-Identifier: MIT OR Apache-2.0
//
// deposit.cpp: the C driver's scene (default definition, 1000 disks) from C++17, through a small
// RAII wrapper that owns the bed's memory. The library never allocates: the wrapper asks
// gb_bed_size()/gb_bed_align() and gets the memory from aligned operator new.
//
//   c++ -std=c++17 -O2 -Iinclude examples/cpp/deposit.cpp target/release/libgranbed.a
//       -Wl,--gc-sections -o deposit_cpp && ./deposit_cpp [theta_c] [seed] [disks]
#include <cinttypes>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>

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

/// Memory from aligned operator new, released with the object. Move-only.
class Memory {
public:
    Memory() = default;
    Memory(std::size_t bytes, std::size_t align)
        : p_(static_cast<unsigned char *>(::operator new(bytes, std::align_val_t(align)))),
          align_(align) {}
    Memory(Memory &&o) noexcept : p_(std::exchange(o.p_, nullptr)), align_(o.align_) {}
    Memory &operator=(Memory &&o) noexcept {
        if (this != &o) {
            reset();
            p_ = std::exchange(o.p_, nullptr);
            align_ = o.align_;
        }
        return *this;
    }
    Memory(const Memory &) = delete;
    Memory &operator=(const Memory &) = delete;
    ~Memory() { reset(); }
    unsigned char *get() const { return p_; }

private:
    void reset() noexcept {
        if (p_ != nullptr) ::operator delete(p_, std::align_val_t(align_));
        p_ = nullptr;
    }
    unsigned char *p_ = nullptr;
    std::size_t align_ = 0;
};

/// A bed and the memory it lives in. Move-only; the memory is released with the object.
class Bed {
public:
    /// A bed made from `def` with room for `deposited` disks on top of its base row.
    Bed(const GbBedDef &def, std::size_t deposited) {
        std::size_t base = 0, bytes = 0;
        check(gb_bed_def_base_count(&def, &base), "gb_bed_def_base_count");
        check(gb_bed_size(&def, base + deposited, &bytes), "gb_bed_size");
        Memory mem(bytes, gb_bed_align());
        GbBed *bed = nullptr;
        check(gb_bed_init(mem.get(), bytes, &def, base + deposited, &bed), "gb_bed_init");
        mem_ = std::move(mem);  // moving the owner does not move the memory: `bed` stays valid
        bed_ = bed;
    }
    Bed(Bed &&o) noexcept : mem_(std::move(o.mem_)), bed_(std::exchange(o.bed_, nullptr)) {}
    Bed &operator=(Bed &&o) noexcept {
        if (this != &o) {
            release();
            mem_ = std::move(o.mem_);
            bed_ = std::exchange(o.bed_, nullptr);
        }
        return *this;
    }
    Bed(const Bed &) = delete;
    Bed &operator=(const Bed &) = delete;
    ~Bed() { release(); }

    void deposit(std::size_t n) { check(gb_bed_deposit(bed_, n), "gb_bed_deposit"); }

    GbMetrics measure(const GbMetricsDef &def = gb_metrics_def_default()) const {
        GbMetrics m;
        check(gb_bed_measure(bed_, &def, &m), "gb_bed_measure");
        return m;
    }

    std::uint64_t state_hash() const {
        std::uint64_t h = 0;
        check(gb_bed_state_hash(bed_, &h), "gb_bed_state_hash");
        return h;
    }

    std::size_t len() const {
        std::size_t n = 0;
        check(gb_bed_len(bed_, &n), "gb_bed_len");
        return n;
    }

    std::size_t base_count() const {
        std::size_t n = 0;
        check(gb_bed_base_count(bed_, &n), "gb_bed_base_count");
        return n;
    }

private:
    /// Clears the bed's magic (so a stale GbBed* is refused) before the memory goes.
    void release() noexcept {
        if (bed_ != nullptr && gb_bed_deinit(bed_) != GB_STATUS_OK) {
            // Nothing to do in a destructor: the memory is released either way.
        }
        bed_ = nullptr;
    }
    Memory mem_;
    GbBed *bed_ = nullptr;
};

}  // namespace granbed

int main(int argc, char **argv) {
    try {
        GbBedDef def = gb_bed_def_default();
        std::size_t disks = 1000;
        if (argc > 1) def.theta_c_deg = std::stod(argv[1]);
        if (argc > 2) def.seed = std::stoull(argv[2]);
        if (argc > 3) disks = std::stoull(argv[3]);

        granbed::Bed made(def, disks);
        granbed::Bed bed = std::move(made);  // the wrapper moves; the bed stays where it is
        bed.deposit(disks);
        const GbMetrics m = bed.measure();
        const GbCounters &c = m.counters;

        std::printf("granbed %s\n", gb_version());
        std::printf("scene width=%.9f theta_c=%.9f seed=%" PRIu64 " disks=%zu\n", def.width,
                    def.theta_c_deg, def.seed, disks);
        std::printf("bed len=%zu base=%zu deposited=%" PRIu64 " contacts=%" PRIu64
                    " bulk=%" PRIu64 "\n",
                    bed.len(), bed.base_count(), m.deposited, m.contacts, m.bulk_disks);
        std::printf("rho=%.9f z=%.9f z_bulk=%.9f\n", m.rho, m.z, m.z_bulk);
        std::printf("fabric xx=%.9f xy=%.9f yy=%.9f anisotropy=%.9f theta_f=%.9f\n", m.fabric[0],
                    m.fabric[1], m.fabric[2], m.anisotropy, m.theta_f_deg);
        std::printf("envelope h_min=%.9f h_mean=%.9f h_max=%.9f\n", m.h_min, m.h_mean, m.h_max);
        std::printf("p");
        for (double p : m.p) std::printf(" %.9f", p);
        std::printf("\n");
        std::printf("counters stuck_first=%" PRIu64 " stuck_after_fall=%" PRIu64
                    " stuck_second=%" PRIu64 " local_min=%" PRIu64 " floor=%" PRIu64
                    " rolled=%" PRIu64 " fell_off=%" PRIu64 " event_cap=%" PRIu64 "\n",
                    c.stuck_first, c.stuck_after_fall, c.stuck_second, c.local_min, c.floor,
                    c.rolled, c.fell_off, c.event_cap);
        std::printf("hash=0x%016" PRIX64 "\n", bed.state_hash());
        return 0;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
