//! Tests of the active bar: its energy derivatives hot and cold against central differences,
//! the switch of its stress-free length, and its force against the coil-spring law.

use super::*;
use crate::numeric::finite_difference::{
    compare, gradient, jacobian, scaled_floor, step_with_offset,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Relative tolerances of the energy-level finite-difference test (docs/validation.md):
/// gradient, Hessian; entries below `FLOOR x` the largest are compared against that floor.
/// A cold actuator near its installed length has a small gradient `K (L - L0) e` while the
/// truncation error of its difference, `~ K h^2 / L`, is not small: the gradient's worst
/// relative error is larger there (measured with this seed: 1.2e-7 cold, 1.2e-8 hot; Hessian
/// 1.4e-8 and 3.0e-9).
const TOLERANCE: [f64; 2] = [1e-6, 1e-7];
const FLOOR: f64 = 1e-3;

/// The paper's coil between two random attachment points 10 to 60 mm apart, installed at a
/// random length of 20 to 50 mm, in `state`, 0.1 m from the origin.
fn random_actuator(rng: &mut ChaCha8Rng, state: ActuatorState) -> (Vec<f64>, ActiveBar) {
    let a: Vec<f64> = (0..3).map(|_| 0.1 + rng.gen_range(-0.02..0.02)).collect();
    let dir = nalgebra::Vector3::<f64>::new(
        rng.gen_range(-1.0..1.0),
        rng.gen_range(-1.0..1.0),
        rng.gen_range(-1.0..1.0),
    )
    .normalize();
    let d = rng.gen_range(0.01..0.06) * dir;
    let x = vec![a[0], a[1], a[2], a[0] + d.x, a[1] + d.y, a[2] + d.z];
    let mut bar = ActiveBar::new([0, 1], CoilSpring::paper(), rng.gen_range(0.02..0.05));
    bar.set_state(state);
    (x, bar)
}

#[test]
fn derivatives_match_central_differences_hot_and_cold() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for state in [ActuatorState::Cold, ActuatorState::Hot] {
        let mut worst = [0.0_f64; 2];
        for trial in 0..100 {
            let (x, bar) = random_actuator(&mut rng, state);
            let what = format!("{state:?} trial {trial}");
            let (e, g, h) = bar.derivatives(&x, true).unwrap();
            let h = h.unwrap();
            let length = bar.length(&x);
            let stretch = length - bar.rest_length_when(state);
            assert!((e - 0.5 * bar.rate() * stretch * stretch).abs() <= 1e-15 * e.max(1e-300));
            let step = step_with_offset(length, 0.2);
            let energy = |y: &[f64]| bar.derivatives(y, false).unwrap().0;
            let fd = gradient(energy, &x, step);
            let m = compare(g.as_slice(), &fd, scaled_floor(g.as_slice(), FLOOR));
            assert!(m.worst <= TOLERANCE[0], "{what}: gradient {m}");
            let fd2 = jacobian(
                |y, out| out.copy_from_slice(bar.derivatives(y, false).unwrap().1.as_slice()),
                &x,
                6,
                step,
            );
            let m2 = compare(h.as_slice(), fd2.as_slice(), scaled_floor(h.as_slice(), FLOOR));
            assert!(m2.worst <= TOLERANCE[1], "{what}: Hessian {m2}");
            worst = [worst[0].max(m.worst), worst[1].max(m2.worst)];
        }
        println!(
            "active bar {state:?}: worst relative error, gradient {:.1e}, Hessian {:.1e}",
            worst[0], worst[1]
        );
    }
}

#[test]
fn cold_is_force_free_at_the_installed_length_and_hot_pulls_to_the_free_length() {
    let s = CoilSpring::paper();
    let x = [0.0, 0.0, 0.0, 0.0, 0.0356, 0.0];
    let mut a = ActiveBar::new([0, 1], s, 0.0356);
    assert_eq!((a.state, a.rest_length), (ActuatorState::Cold, 0.0356));
    let (e, g, _) = a.derivatives(&x, false).unwrap();
    assert_eq!((e, g.amax(), a.tension(&x)), (0.0, 0.0, 0.0));
    a.set_state(ActuatorState::Hot);
    assert_eq!(a.rest_length, s.free_length);
    // K (L - L_free) along the bar: node 1 is pulled back towards node 0 (-y)
    let pull = s.rate() * (0.0356 - 0.019);
    let (_, g, _) = a.derivatives(&x, false).unwrap();
    assert!((a.tension(&x) - pull).abs() <= 1e-15 * pull);
    assert!((g[4] - pull).abs() <= 1e-15 * pull && (g[1] + pull).abs() <= 1e-15 * pull);
    assert_eq!([g[0], g[2], g[3], g[5]], [0.0; 4]);
    a.set_state(ActuatorState::Cold);
    assert_eq!(a.rest_length, 0.0356, "cooling restores the installed length");
    let err = a.derivatives(&[0.1; 6], false).unwrap_err();
    assert_eq!(err.to_string(), "active bar (nodes [0, 1]) has zero length");
    assert_eq!(err.at(1).to_string(), "active bar 1 (nodes [0, 1]) has zero length");
}
