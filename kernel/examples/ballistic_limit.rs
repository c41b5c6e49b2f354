//! The ballistic limit (theta_c = 90) at growing size, and its landing-angle distribution against
//! the isolated-disk prediction p(theta) = cos(theta)/2 of the paper (Sec. III.B). See docs/model.md.
//! Run: `cargo run --release -p granbed --example ballistic_limit`.
use granbed::metrics::{self, Band, MetricsDef};
use granbed::{BedDef, BedMut, BedState, Disk, Layout};
fn main() {
    for (w, n) in [(32.0, 1000usize), (32.0, 10000), (256.0, 100000)] {
        let def = BedDef {
            theta_c_deg: 90.0,
            width: w,
            seed: 3,
            ..BedDef::default()
        };
        let l = Layout::for_def(&def, def.base_count() + n).unwrap();
        let mut st = BedState::new(&def, &l).unwrap();
        let (mut d, mut nx, mut g) = (
            vec![Disk::ZERO; l.capacity],
            vec![0; l.capacity],
            vec![0; l.grid_words],
        );
        let mut b = BedMut::init(&mut st, &mut d, &mut nx, &mut g, &def, &l).unwrap();
        b.deposit(n).unwrap();
        let m = metrics::measure(&b.as_ref(), &MetricsDef::default()).unwrap();
        let m70 = metrics::measure(
            &b.as_ref(),
            &MetricsDef {
                band: Band::Bottom70,
                ..Default::default()
            },
        )
        .unwrap();
        // rho in an upper sub-band, away from the base: [0.5 y1, y1]
        let y1 = m.band_y1;
        let area: f64 = b
            .as_ref()
            .disks()
            .iter()
            .map(|d| granbed::geometry::disk_area_in_band(d.y, d.r, 0.5 * y1, y1))
            .sum();
        println!(
            "L={w} N={n}: rho={:.4} band=[{:.1},{:.1}] rho70={:.4} rho_upper_half={:.4} a={:.4} theta_f={:.2} h_min={:.1} h_mean={:.1}",
            m.rho,
            m.band_y0,
            m.band_y1,
            m70.rho,
            area / (w * 0.5 * y1),
            m.anisotropy,
            m.theta_f_deg,
            m.h_min,
            m.h_mean
        );
        let mut bins = [0u64; 18];
        let tot = metrics::angle_histogram(&b.as_ref(), 1e-6, &mut bins);
        let pred: Vec<String> = (0..18)
            .map(|k| {
                let a = (-90.0 + 10.0 * k as f64).to_radians();
                let c = a + 10f64.to_radians();
                format!("{:.3}", (c.sin() - a.sin()) / 2.0)
            })
            .collect();
        let got: Vec<String> = bins
            .iter()
            .map(|&c| format!("{:.3}", c as f64 / tot as f64))
            .collect();
        println!(
            "  measured  {}\n  cos/2     {}",
            got.join(" "),
            pred.join(" ")
        );
    }
}
