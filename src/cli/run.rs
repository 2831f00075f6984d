//! `activeweave run [FILE]`: a robot from a problem file (default: the paper's woven corner):
//! rest shape, loaded shape, actuated shape and step size.

use super::output::outln;
use super::output::{ensure_dir, refuse_overwrite, source_name, write_json};
use activeweave::check::{fixed, sci};
use activeweave::design::{verify_step, StepVerification};
use activeweave::io::vtk::{write_vtk, VtkData, VtkMesh};
use activeweave::robot::{walk, RestShape, Robot, Walk};
use activeweave::scene::Problem;
use activeweave::weave::CalibrationSummary;
use anyhow::Context;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// Everything `run` reports (also its JSON output).
#[derive(Debug, Serialize)]
pub struct RunReport<'a> {
    title: &'a str,
    robot: &'static str,
    nodes: usize,
    bars: usize,
    hinges: usize,
    mass_kg: f64,
    self_weight_n: f64,
    payload_multiple: f64,
    payload_n: f64,
    calibration: &'a CalibrationSummary,
    actuators: &'a [activeweave::robot::InstalledActuator],
    rest: &'a RestShape,
    step_m: f64,
    l1_m: f64,
    theta1_rad: f64,
    theta2_rad: f64,
    cycle_steps_m: Vec<f64>,
    /// Every cycle's motion (step, L1, theta1, theta2), the transient ones first.
    cycle_motions: Vec<activeweave::gait::PlanarMotion>,
    /// The periodic orbit: period, transient cycles, means, mismatch.
    orbit: activeweave::gait::Orbit,
    orbit_summary: String,
    gauge_reaction_n: f64,
    newton_increments: usize,
    newton_iterations: usize,
    seconds_form_finding: f64,
    seconds_walk: f64,
    /// Gait model `friction`: which feet stuck in each cycle.
    #[serde(skip_serializing_if = "Option::is_none")]
    friction_feet: Option<Vec<CycleFeet>>,
    /// Self-contact checks of every converged state (docs/theory.md, states a prototype
    /// could take).
    clearance: activeweave::robot::WalkClearance,
    /// With `--verify M`: the step at the finer levels and its Richardson error estimate.
    #[serde(skip_serializing_if = "Option::is_none")]
    verification: Option<StepVerification>,
}

/// The feet that stuck in one friction cycle, and whether that is the rule's choice.
#[derive(Debug, Serialize)]
struct CycleFeet {
    heating: Vec<String>,
    cooling: Vec<String>,
    rule_holds: bool,
}

fn friction_feet(problem: &Problem, w: &Walk) -> Option<Vec<CycleFeet>> {
    let g = &problem.gait;
    let own = |v: Vec<&str>| v.into_iter().map(String::from).collect();
    w.cycles
        .iter()
        .map(|c| {
            c.friction.as_ref().map(|h| CycleFeet {
                heating: own(h.heating_sticking()),
                cooling: own(h.cooling_sticking()),
                rule_holds: h.follows(&g.heating, &g.cooling),
            })
        })
        .collect()
}

/// Loads the problem (or the embedded default); errors name the file.
pub fn load_problem(file: Option<&Path>) -> anyhow::Result<Problem> {
    match file {
        Some(f) => Problem::read(f).with_context(|| source_name(file)),
        None => Ok(Problem::default_corner()),
    }
}

/// Builds the robot of a problem (from `file`, named in errors), with a spinner on a
/// terminal while form-finding runs.
pub fn assemble(problem: &Problem, file: Option<&Path>) -> anyhow::Result<Robot> {
    let spinner = spinner("form-finding the rest shape");
    let robot = problem.assemble_robot().with_context(|| source_name(file));
    spinner.finish_and_clear();
    robot
}

/// A spinner with elapsed time on standard error (drawn only on a terminal).
pub fn spinner(message: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new_spinner().with_message(message.to_string());
    if let Ok(style) = indicatif::ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
        bar.set_style(style);
    }
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

/// The `run` subcommand.
pub fn run(
    file: Option<&Path>,
    json: Option<&Path>,
    vtk: Option<&Path>,
    verify: Option<usize>,
) -> anyhow::Result<()> {
    refuse_overwrite(&file.into_iter().collect::<Vec<_>>(), &json.into_iter().collect::<Vec<_>>())?;
    let problem = load_problem(file)?;
    let t0 = Instant::now();
    let robot = assemble(&problem, file)?;
    let t1 = Instant::now();
    let walking = spinner("loading and gait cycles to the periodic orbit");
    let w =
        walk(&robot, &problem.gait, &problem.solver.equilibrium).with_context(|| source_name(file));
    walking.finish_and_clear();
    let w = w?;
    let t2 = Instant::now();
    let verification = match verify.or(problem.verify.map(|v| v.refinement)) {
        Some(fine) => {
            let bar = spinner(&format!("verifying the step up to refinement {fine}"));
            let v = verify_step(&problem, fine).with_context(|| source_name(file));
            bar.finish_and_clear();
            Some(v?)
        }
        None => None,
    };
    let m = w.motion();
    let report = RunReport {
        title: &problem.title,
        robot: problem.robot.kind(),
        nodes: robot.model.node_count(),
        bars: robot.model.bars.len(),
        hinges: robot.model.hinges.len(),
        mass_kg: robot.loads.mass,
        self_weight_n: robot.loads.self_weight,
        payload_multiple: robot.loads.payload_multiple,
        payload_n: robot.loads.payload,
        calibration: &robot.weave.calibration,
        actuators: &robot.actuators,
        rest: &robot.rest,
        step_m: m.step,
        l1_m: m.l1,
        theta1_rad: m.theta1,
        theta2_rad: m.theta2,
        cycle_steps_m: w.cycles.iter().map(|c| c.motion.step).collect(),
        cycle_motions: w.cycles.iter().map(|c| c.motion).collect(),
        orbit: w.orbit,
        orbit_summary: w.orbit_summary(),
        gauge_reaction_n: w.cycles.iter().map(|c| c.gauge_reaction).fold(0.0, f64::max),
        newton_increments: robot.rest.stats.increments + w.increments(),
        newton_iterations: robot.rest.stats.iterations + w.iterations(),
        seconds_form_finding: (t1 - t0).as_secs_f64(),
        seconds_walk: (t2 - t1).as_secs_f64(),
        friction_feet: friction_feet(&problem, &w),
        clearance: activeweave::robot::inspect_walk(
            &robot,
            &w,
            &activeweave::robot::clearance::Clearance::new(&robot.weave),
        )?,
        verification,
    };
    if let Some(dir) = vtk {
        write_shapes(dir, &robot, &w)?;
    }
    match json {
        Some(path) => write_json(path, &report)?,
        None => print_summary(&report),
    }
    Ok(())
}

fn write_shapes(dir: &Path, robot: &Robot, w: &Walk) -> anyhow::Result<()> {
    ensure_dir(dir)?;
    let lines: Vec<[usize; 2]> = robot
        .model
        .bars
        .iter()
        .map(|b| b.nodes)
        .chain(robot.model.actuators.iter().map(|a| a.main_nodes()))
        .collect();
    let mut shapes: Vec<(&str, &[f64])> = vec![
        ("trivial", &robot.rest.trivial_positions),
        ("rest", &robot.rest.positions),
        ("loaded", &w.loaded.positions),
    ];
    if let Some(c) = w.cycles.first() {
        shapes.push(("actuated", &c.actuated.positions));
        shapes.push(("relaxed_after_cycle", &c.relaxed.positions));
    }
    for (name, x) in shapes {
        let points: Vec<[f64; 3]> = x.chunks(3).map(|p| [p[0], p[1], p[2]]).collect();
        let disp: Vec<[f64; 3]> = points
            .iter()
            .zip(robot.rest.positions.chunks(3))
            .map(|(p, r)| [p[0] - r[0], p[1] - r[1], p[2] - r[2]])
            .collect();
        let mesh = VtkMesh { points: &points, lines: &lines, triangles: &robot.weave.triangles };
        let data = VtkData::new().with_point_vectors("displacement_from_rest", disp);
        write_vtk(&dir.join(format!("{name}.vtk")), name, &mesh, &data)?;
    }
    eprintln!(
        "wrote trivial, rest, loaded, actuated and relaxed_after_cycle shapes to {}",
        dir.display()
    );
    Ok(())
}

fn print_summary(r: &RunReport) {
    let c = r.calibration;
    outln!("{}", if r.title.is_empty() { "activeweave run" } else { r.title });
    outln!(
        "  robot            {} ({} nodes, {} bars, {} hinges; refinement {}, {:?} diagonals)",
        r.robot,
        r.nodes,
        r.bars,
        r.hinges,
        c.refinement,
        c.diagonals
    );
    outln!("  mass             {:.2} g (self-weight {:.4} N)", r.mass_kg * 1e3, r.self_weight_n);
    outln!("  calibration      ribbon bar {:.4e} N/m, shear bar {:.4e} N/m (factor {}), bending hinge {:.4e} N m/rad (scale {:.3}), twisting hinge {:.4e} N m/rad, bar/hinge ratio {:.2e}", c.ribbon_bar, c.shear_bar, c.weave_shear_factor, c.bending_hinge, c.bending_scale, c.twisting_hinge, c.bar_hinge_ratio);
    for (i, a) in r.actuators.iter().enumerate() {
        outln!("  SMA {i}            {} - {} (nodes {:?}), rate {:.1} N/m, installed {:.2} mm, hot pull {:.3} N, wire stress {:.0} MPa", a.ends[0], a.ends[1], a.nodes, a.rate, a.installed_length * 1e3, a.hot_pull, a.hot_stress * 1e-6);
    }
    let rs = r.rest;
    outln!("  rest shape       apex height {:.2} mm (trivial {:.2} mm), feet triangle {:.1}/{:.1}/{:.1} mm (trivial {:.1}), pre-stress energy {:.3e} J", rs.height * 1e3, rs.trivial_height * 1e3, rs.foot_triangle[0] * 1e3, rs.foot_triangle[1] * 1e3, rs.foot_triangle[2] * 1e3, rs.trivial_foot_triangle[0] * 1e3, rs.energy.strain());
    let path = match rs.stats.bar_softening {
        s if s < 1.0 => format!("continuation with bars softened {s} x"),
        _ => "plain rest-angle ramp".to_string(),
    };
    outln!(
        "  form-finding     {path}: {} increments, {} Newton iterations",
        rs.stats.increments,
        rs.stats.iterations
    );
    outln!(
        "  payload          {} x self-weight = {:.4} N on the tray",
        r.payload_multiple,
        r.payload_n
    );
    outln!(
        "  step size        {} mm per cycle, the mean over the period (cycles: {})",
        fixed(r.step_m * 1e3, 4),
        r.cycle_steps_m.iter().map(|s| fixed(s * 1e3, 4)).collect::<Vec<_>>().join(", ")
    );
    outln!(
        "  gait             {}, repeated to {} of the step",
        r.orbit_summary,
        sci(r.orbit.mismatch, 1)
    );
    outln!(
        "  steering         L1 {} mm, theta1 {} rad, theta2 {} rad",
        fixed(r.l1_m * 1e3, 4),
        fixed(r.theta1_rad, 4),
        sci(r.theta2_rad, 2)
    );
    outln!("  clearance        {}", r.clearance.summary());
    if let Some(v) = &r.verification {
        print_verification(v);
    }
    for (k, f) in r.friction_feet.iter().flatten().enumerate() {
        outln!(
            "  stuck (friction) cycle {}: heating [{}], cooling [{}] ({})",
            k + 1,
            f.heating.join(", "),
            f.cooling.join(", "),
            if f.rule_holds { "as the rule" } else { "not the rule" }
        );
    }
    outln!(
        "  newton           {} increments, {} iterations",
        r.newton_increments,
        r.newton_iterations
    );
    outln!(
        "  time             {:.1} ms form-finding, {:.1} ms loading and gait",
        r.seconds_form_finding * 1e3,
        r.seconds_walk * 1e3
    );
}

fn print_verification(v: &StepVerification) {
    let steps: Vec<String> = v
        .levels
        .iter()
        .map(|l| {
            format!("m = {}: {} mm (period {})", l.refinement, fixed(l.step_m * 1e3, 4), l.period)
        })
        .collect();
    outln!("  verification     {}", steps.join(", "));
    let r = &v.richardson;
    match (r.order, r.extrapolated, v.relative_error()) {
        (Some(p), Some(star), Some(e)) => outln!(
            "  error estimate   Richardson: {} order {}, extrapolated step {} mm, this \
             fidelity's error {} mm ({}%)",
            if r.observed { "observed" } else { "assumed" },
            fixed(p, 2),
            fixed(star * 1e3, 4),
            fixed(r.errors[0].unwrap_or(f64::NAN) * 1e3, 4),
            fixed(100.0 * e, 1)
        ),
        _ => {
            let last = v.levels.last().map_or(f64::NAN, |l| l.step_m);
            let first = v.levels.first().map_or(f64::NAN, |l| l.step_m);
            outln!(
                "  error estimate   none ({}); the finest level differs by {} mm ({}%)",
                r.note.as_deref().unwrap_or("no order"),
                fixed((first - last) * 1e3, 4),
                fixed(100.0 * (first - last) / last.abs().max(f64::MIN_POSITIVE), 1)
            )
        }
    }
}
