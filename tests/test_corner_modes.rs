//! Goal: the eigenmodes of the paper's woven corner (free-free, rest shape, no SMAs): six
//! rigid modes, a double flexible mode 7 that is bending-dominated, a stretching-dominated
//! stiff mode that carries the payload, and the stiff/flexible ratio. The paper reports a
//! ratio "more than 100" with its z-participation rule; docs/validation.md compares.
//! Every number of the eigenmode table of docs/validation.md is asserted here at its printed
//! precision (regression values of this model, except the paper's column).

mod common;

use activeweave::modal::{modes, EigenSolver, ModalSettings};
use activeweave::robot::{rest_modes, Robot, StiffRule};
use activeweave::scene::{Problem, RobotSpec};
use common::doc;

const MODES_TABLE: &str = "| quantity | paper | computed |";

/// `26586` as `26 586` (the doc's thousands separator).
pub fn grouped(v: f64) -> String {
    let digits = format!("{:.0}", v);
    let mut out = String::new();
    for (i, ch) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(' ');
        }
        out.push(ch);
    }
    out
}

fn robot(m: usize) -> Robot {
    let mut problem = Problem::default_corner();
    if let RobotSpec::Corner(spec) = &mut problem.robot {
        spec.refinement = m;
    }
    problem.assemble_robot().unwrap()
}

#[test]
fn flexible_and_stiff_modes_of_the_corner() {
    let r = robot(1);
    let m = rest_modes(&r, None, StiffRule::WorkConjugate).unwrap();
    let a = &m.analysis;
    assert_eq!(a.rigid_count, 6);
    doc::assert_cell_has(&doc::row(MODES_TABLE, "rigid modes")[2], "6", "rigid modes");
    assert_eq!(
        (a.flexible.first_mode, a.flexible.multiplicity),
        (7, 2),
        "three-fold symmetry: mode 7 is double"
    );
    let f7 = a.modes[6].fractions.as_ref().unwrap();
    assert!(f7.hinges > 0.5, "mode 7 is bending-dominated: {}", f7.hinges);
    let row = doc::row(MODES_TABLE, "flexible mode");
    let flexible = format!(
        "mode {}, double (three-fold symmetry), {:.2} N/m, {:.0}% bending/twisting",
        a.flexible.first_mode,
        a.flexible.eigenvalue,
        100.0 * f7.hinges
    );
    doc::assert_cell_has(&row[2], &flexible, "flexible mode");
    // the work-conjugate rule: the stretching mode that carries the tray load
    let stiff = &a.modes[a.stiff.first_mode - 1];
    let fs = stiff.fractions.as_ref().unwrap();
    assert!(
        fs.bars > 0.5,
        "stiff mode {} is stretching-dominated: {}",
        a.stiff.first_mode,
        fs.bars
    );
    assert!(a.stiff_to_flexible_ratio > 100.0, "ratio {}", a.stiff_to_flexible_ratio);
    let row = doc::row_starting(MODES_TABLE, "stiff mode, work-conjugate rule");
    let work = format!(
        "mode {}, {:.2e} N/m, {:.0}% stretching, {:.1}% of the load vector",
        a.stiff.first_mode,
        a.stiff.eigenvalue,
        100.0 * fs.bars,
        100.0 * a.stiff.score
    );
    doc::assert_cell_has(&row[2], &work, "work-conjugate stiff mode");
    // the paper's rule: modes 16-40 have a similar z participation, and a quarter of all the
    // modes past the 15th are within 0.1 of the largest
    let p = rest_modes(&r, None, StiffRule::Paper).unwrap();
    let pa = &p.analysis;
    assert!(pa.stiff.first_mode >= 16);
    let z: Vec<f64> = pa.modes[15..].iter().map(|s| s.z_participation).collect();
    let first25 = &z[..25];
    let (z_min, z_max) = (
        first25.iter().cloned().fold(f64::MAX, f64::min),
        first25.iter().cloned().fold(f64::MIN, f64::max),
    );
    let best = pa.stiff.score;
    let largest = z.iter().cloned().fold(f64::MIN, f64::max);
    assert!((best - largest).abs() < 1e-12, "the rule takes the largest: {best} vs {largest}");
    let close = z.iter().filter(|&&v| v > best - 0.1).count();
    let fp = pa.modes[pa.stiff.first_mode - 1].fractions.as_ref().unwrap();
    let row = doc::row_starting(MODES_TABLE, "stiff mode, paper rule");
    let paper = format!(
        "mode {}, {:.1} N/m, {:.0}% bending: the rule is ill-posed here, modes 16-40 all have z \
         participation {z_min:.2}-{z_max:.2} (the largest, {best:.2}, picks mode {}), and {close} \
         of the {} modes past the 15th are within 0.1 of it",
        pa.stiff.first_mode,
        pa.stiff.eigenvalue,
        100.0 * fp.hinges,
        pa.stiff.first_mode,
        z.len(),
    );
    doc::assert_cell_has(&row[2], &paper, "paper-rule stiff mode");
    let row = doc::row(MODES_TABLE, "stiff / flexible eigenvalue ratio");
    let ratios = format!(
        "{} (paper rule), {} (work-conjugate rule)",
        grouped(pa.stiff_to_flexible_ratio),
        grouped(a.stiff_to_flexible_ratio)
    );
    doc::assert_cell_has(&row[2], &ratios, "ratios");
    // suggestions come from the flexible cluster and the tray
    assert!(!m.actuator_suggestions.is_empty() && !m.load_suggestions.is_empty());
    let tray = r.weave.set("tray").unwrap();
    assert!(m.load_suggestions.iter().all(|s| tray.contains(&s.node)));
}

#[test]
fn dense_and_partial_agree_on_the_refined_corner() {
    let r = robot(2);
    let x = &r.rest.positions;
    let mk = |solver| ModalSettings { count: 24, solver, ..Default::default() };
    let d = modes(&r.weave.model, x, &mk(EigenSolver::Dense)).unwrap();
    let p = modes(&r.weave.model, x, &mk(EigenSolver::Partial)).unwrap();
    let top = d.eigenvalues.last().unwrap().abs();
    for (k, (a, b)) in d.eigenvalues.iter().zip(&p.eigenvalues).enumerate().skip(6) {
        assert!((a - b).abs() < 1e-8 * a.abs().max(1e-6 * top), "mode {}: {a} vs {b}", k + 1);
    }
    assert_eq!(d.flexible.multiplicity, p.flexible.multiplicity);
}
