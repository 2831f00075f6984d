//! Newton at extreme bar/hinge stiffness ratios: two triangular panels of stiff bars fold
//! about their shared axis under a tip load `F` (hinge 0.02 N m/rad, r = 50 mm); the
//! rigid-panel closed form is `k phi = F r cos phi`. Prints, for each ratio
//! `k_bar r^2 / k_hinge` and load, the Newton iterations and the closed-form residual, or
//! the typed error.
//!
//! Run: `cargo run --release --example stiffness_ratio` (the table in docs/validation.md).

use activeweave::model::sample::folding_panels;
use activeweave::solve::{solve_static, NewtonSettings, StaticProblem, Supports};

fn main() {
    let (r, k_hinge) = (0.05, 0.02);
    println!("| ratio | F (N) | fold (rad) | Newton iterations | increments | closed-form residual (N m) |");
    println!("|---|---|---|---|---|---|");
    for ratio in [1e4, 1e6, 1e8, 1e10, 1e12] {
        for f in [1e-4, 0.1, 1.0] {
            let m = folding_panels(r, ratio * k_hinge / (r * r), k_hinge, f);
            let s = Supports::none().fix(0, [true; 3]).fix(1, [true; 3]).fix(2, [true; 3]);
            let settings = NewtonSettings { increments: 10, ..Default::default() };
            match solve_static(&StaticProblem::loads_from_zero(&m, &s), &settings) {
                Ok(eq) => {
                    let phi = (-eq.positions[11]).atan2(-eq.positions[10]);
                    println!(
                        "| {ratio:.0e} | {f} | {phi:.4} | {} | {} | {:.1e} |",
                        eq.stats.iterations,
                        eq.stats.increments,
                        k_hinge * phi - f * r * phi.cos()
                    );
                }
                Err(e) => {
                    let what = e.to_string();
                    let short = what.split(':').next().unwrap_or(&what);
                    println!("| {ratio:.0e} | {f} | - | - | - | error: {short} |");
                }
            }
        }
    }
}
