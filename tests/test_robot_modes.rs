//! Goal: the eigen analysis of every robot with its problem file (work-conjugate rule): six
//! rigid modes, a bending-dominated flexible mode, a stretching-dominated stiff mode that the
//! payload loads, and a stiff/flexible ratio above 100; the robots' eigenmode table of
//! docs/validation.md at its printed precision (regression values of this model).

mod common;

use activeweave::robot::{rest_modes, StiffRule};
use activeweave::scene::Problem;
use common::doc;
use std::path::Path;

const TABLE: &str =
    "| robot | flexible mode (N/m), bending share | stiff mode (N/m), stretching share | ratio |";

/// Three significant digits as the doc prints them: `11.5`, `0.403`, `1.41e3`.
fn sig3(v: f64) -> String {
    if v >= 1e3 {
        format!("{v:.2e}")
    } else {
        let decimals = (2 - v.abs().log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    }
}

/// `26586` as `26 586`.
fn grouped(v: f64) -> String {
    let digits = format!("{v:.0}");
    let mut out = String::new();
    for (i, ch) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(' ');
        }
        out.push(ch);
    }
    out
}

#[test]
fn number_formats_of_the_table() {
    assert_eq!(
        [sig3(11.53), sig3(0.4031), sig3(0.2786), sig3(3.771), sig3(1412.0), sig3(307_000.0)],
        ["11.5", "0.403", "0.279", "3.77", "1.41e3", "3.07e5"].map(String::from)
    );
    assert_eq!(
        [grouped(83.2), grouped(26586.0), grouped(1139586.0)],
        ["83", "26 586", "1 139 586"]
    );
}

#[test]
fn modes_of_every_robot() {
    for name in ["corner", "cube", "walker", "crawler", "dog"] {
        let problem = Problem::read(Path::new(&format!("problems/woven_{name}.toml"))).unwrap();
        let robot = problem.assemble_robot().unwrap();
        let m = rest_modes(&robot, None, StiffRule::WorkConjugate)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let a = &m.analysis;
        assert_eq!(a.rigid_count, 6, "{name}");
        let flex = a.modes[a.flexible.first_mode - 1].fractions.as_ref().unwrap();
        let stiff = a.modes[a.stiff.first_mode - 1].fractions.as_ref().unwrap();
        // shares of phi^T K phi: with the bars' geometric stiffness of the pre-stressed rest
        // shape (negative in compression) they need not lie in [0, 1]; the hinges carry more
        // of the flexible mode than the bars except in the closed cube (trellis shear)
        assert!((flex.hinges + flex.bars - 1.0).abs() < 1e-9, "{name}: shares {flex:?}");
        assert_eq!(flex.hinges > flex.bars, name != "cube", "{name}: flexible mode {flex:?}");
        assert!(stiff.bars > 0.9, "{name}: stiff mode stretching share {}", stiff.bars);
        assert!(a.stiff_to_flexible_ratio > 100.0, "{name}: ratio {}", a.stiff_to_flexible_ratio);
        let row = doc::row(TABLE, name);
        let double = if a.flexible.multiplicity == 2 { " (double)" } else { "" };
        let flexible = format!(
            "{}{double}, {}, {:.0}%",
            a.flexible.first_mode,
            sig3(a.flexible.eigenvalue),
            100.0 * flex.hinges
        );
        assert_eq!(row[1], flexible, "docs/validation.md, {name}: flexible mode");
        let stiff_cell = format!(
            "{}, {:.2e}, {:.0}%",
            a.stiff.first_mode,
            a.stiff.eigenvalue,
            100.0 * stiff.bars
        );
        assert_eq!(row[2], stiff_cell, "docs/validation.md, {name}: stiff mode");
        assert_eq!(row[3], grouped(a.stiff_to_flexible_ratio), "docs/validation.md, {name}: ratio");
    }
}
