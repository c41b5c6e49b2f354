//! Quick look at the CA model: metrics per theta_c for a few seeds (development aid).
use granbed::{BedDef, BedMut, BedState, Disk, Layout, metrics};
fn main() {
    for t in [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0] {
        let (mut r, mut z, mut a, mut tf) = (0.0, 0.0, 0.0, 0.0);
        let runs = 10;
        for s in 0..runs {
            let def = BedDef {
                theta_c_deg: t,
                seed: s + 1,
                ..BedDef::default()
            };
            let l = Layout::for_def(&def, 1032).unwrap();
            let mut st = BedState::new(&def, &l).unwrap();
            let (mut d, mut n, mut g) = (
                vec![Disk::ZERO; l.capacity],
                vec![0; l.capacity],
                vec![0; l.grid_words],
            );
            let mut b = BedMut::init(&mut st, &mut d, &mut n, &mut g, &def, &l).unwrap();
            b.deposit(1000).unwrap();
            let m = metrics::measure(&b.as_ref(), &Default::default()).unwrap();
            r += m.rho;
            z += m.z;
            a += m.anisotropy;
            tf += m.theta_f_deg;
        }
        let k = runs as f64;
        println!(
            "theta_c {t:4}: rho {:.4} z {:.3} a {:.3} theta_f {:.2}",
            r / k,
            z / k,
            a / k,
            tf / k
        );
    }
    let def = BedDef {
        theta_c_deg: 40.0,
        seed: 7,
        ..BedDef::default()
    };
    let l = Layout::for_def(&def, 232).unwrap();
    let mut st = BedState::new(&def, &l).unwrap();
    let (mut d, mut n, mut g) = (
        vec![Disk::ZERO; l.capacity],
        vec![0; l.capacity],
        vec![0; l.grid_words],
    );
    let mut b = BedMut::init(&mut st, &mut d, &mut n, &mut g, &def, &l).unwrap();
    b.deposit(200).unwrap();
    println!(
        "{:?}",
        metrics::measure(&b.as_ref(), &Default::default()).unwrap()
    );
}
