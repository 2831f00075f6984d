//! `activeweave check-gradients [FILE]`: the adjoint gradients of the walk against central
//! differences, row by row (like OpenMDAO's `check_partials`); exit code 1 when a row fails.

use super::output::{outln, refuse_overwrite, source_name, write_json};
use super::run::{assemble, load_problem};
use activeweave::sensitivity::check::{central_difference, judge, relative_error, Status};
use activeweave::sensitivity::{gait_gradient, Functional, Parameter};
use anyhow::Context;
use serde::Serialize;
use std::path::Path;

/// Relative solver tolerance of the check's walks: differences must resolve 1e-6.
const CHECK_TOLERANCE: f64 = 1e-13;

/// Above this many DOFs the eigenvalue functionals are left out unless named.
const DENSE_EIGEN_DOFS: usize = 1500;

/// One row of the check.
#[derive(Debug, Serialize)]
pub struct Row {
    functional: &'static str,
    parameter: String,
    value: f64,
    adjoint: f64,
    finite_difference: f64,
    absolute_error: f64,
    relative_error: f64,
    step: f64,
    agreement: f64,
    /// `ok`, `fail`, or `unresolved` (the differences cannot tell: noise, or an error within
    /// 10 x their own agreement between neighbouring steps, `agreement`).
    /// `relative_error` is relative to `max(|adjoint|, |differences|, 1e-3 |J| / |p|)`.
    status: &'static str,
    note: Option<String>,
}

/// Options of the subcommand.
pub struct CheckArgs<'a> {
    /// Problem file (default: the embedded corner).
    pub file: Option<&'a Path>,
    /// Parameter names to check (default: all).
    pub params: Option<&'a str>,
    /// Functional names to check (default: all, or the state functionals above 1500 DOFs).
    pub functionals: Option<&'a str>,
    /// Largest accepted relative error.
    pub tolerance: f64,
    /// JSON output.
    pub json: Option<&'a Path>,
    /// Test only: flip the sign of this parameter's adjoint (the check must then fail).
    pub flip_sign: Option<&'a str>,
}

/// The `check-gradients` subcommand; `Ok(false)` when a row fails.
pub fn run(args: CheckArgs) -> anyhow::Result<bool> {
    refuse_overwrite(
        &args.file.into_iter().collect::<Vec<_>>(),
        &args.json.into_iter().collect::<Vec<_>>(),
    )?;
    activeweave::check::Range::positive_up_to(1.0)
        .check("--tolerance", args.tolerance)
        .map_err(anyhow::Error::msg)?;
    let mut problem = load_problem(args.file)?;
    problem.solver.equilibrium.relative_tolerance = CHECK_TOLERANCE;
    problem.solver.equilibrium.path_tolerance = problem.solver.equilibrium.path_tolerance.min(1e-9);
    // the weave parameters form-find again at every difference: as tight as the states
    let weave_names = ["youngs_modulus", "weave_shear_factor", "ribbon_thickness"];
    if args.params.is_some_and(|l| l.split(',').any(|n| weave_names.contains(&n.trim()))) {
        problem.solver.form_finding.relative_tolerance = CHECK_TOLERANCE;
    }
    let robot = assemble(&problem, args.file)?;
    let mut params = Parameter::all(&robot);
    if let Some(list) = args.params {
        let wanted: Vec<&str> = list.split(',').map(str::trim).collect();
        params.extend(Parameter::weave(&robot));
        let known: Vec<String> = params.iter().map(|p| p.name.clone()).collect();
        if let Some(bad) = wanted.iter().find(|w| !known.iter().any(|k| k == *w)) {
            anyhow::bail!("unknown parameter '{bad}' (parameters: {})", known.join(", "));
        }
        params.retain(|p| wanted.contains(&p.name.as_str()));
    }
    let functionals: Vec<Functional> = match args.functionals {
        Some(list) => {
            let mut out = Vec::new();
            for name in list.split(',').map(str::trim) {
                let Some(f) = Functional::ALL.iter().find(|f| f.name() == name) else {
                    let known: Vec<&str> = Functional::ALL.iter().map(|f| f.name()).collect();
                    anyhow::bail!(
                        "unknown functional '{name}' (functionals: {})",
                        known.join(", ")
                    );
                };
                out.push(*f);
            }
            out
        }
        None if robot.model.dof_count() > DENSE_EIGEN_DOFS => {
            eprintln!(
                "{} DOFs: the stability margin is left out (a dense eigen solve per \
                 evaluation); name it with --functionals to include it",
                robot.model.dof_count()
            );
            let mut out = Functional::STATES.to_vec();
            out.push(Functional::FlexibleEigenvalue);
            out
        }
        None => Functional::ALL.to_vec(),
    };
    let (gait, newton) = (&problem.gait, &problem.solver.equilibrium);
    let g = gait_gradient(&robot, gait, newton, &params, &functionals)
        .with_context(|| source_name(args.file))?;
    let bar = indicatif::ProgressBar::new(params.len() as u64).with_message("finite differences");
    let mut rows = Vec::new();
    for (k, p) in params.iter().enumerate() {
        let fd = central_difference(&robot, gait, newton, p, &functionals);
        for (f, func) in functionals.iter().enumerate() {
            let flip = args.flip_sign == Some(p.name.as_str());
            let adjoint = if flip { -g.gradient[f][k] } else { g.gradient[f][k] };
            rows.push(row(func, p, g.values[k], adjoint, &fd[f], args.tolerance));
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    match args.json {
        Some(path) => write_json(path, &rows)?,
        None => print_table(&rows, args.tolerance),
    }
    Ok(rows.iter().all(|r| r.status != "fail"))
}

fn row(
    func: &Functional,
    p: &Parameter,
    value: f64,
    adjoint: f64,
    fd: &activeweave::sensitivity::check::Difference,
    tolerance: f64,
) -> Row {
    let absolute_error = (adjoint - fd.value).abs();
    let relative_error = relative_error(adjoint, fd);
    let status = match judge(adjoint, fd, tolerance) {
        Status::Ok => "ok",
        Status::Unresolved => "unresolved",
        Status::Fail => "fail",
    };
    Row {
        functional: func.name(),
        parameter: p.name.clone(),
        value,
        adjoint,
        finite_difference: fd.value,
        absolute_error,
        relative_error,
        step: fd.step,
        agreement: fd.agreement,
        status,
        note: fd.note.clone(),
    }
}

fn print_table(rows: &[Row], tolerance: f64) {
    outln!(
        "{:<8} {:<20} {:>16} {:>16} {:>9} {:>9}  status",
        "function",
        "parameter",
        "adjoint",
        "differences",
        "rel. err",
        "step"
    );
    for r in rows {
        outln!(
            "{:<8} {:<20} {:>16.9e} {:>16.9e} {:>9.1e} {:>9.1e}  {}",
            r.functional,
            r.parameter,
            r.adjoint,
            r.finite_difference,
            r.relative_error,
            r.step,
            r.status
        );
    }
    let fails = rows.iter().filter(|r| r.status == "fail").count();
    let unresolved = rows.iter().filter(|r| r.status == "unresolved").count();
    outln!(
        "{} rows: {} ok, {unresolved} unresolved (the differences cannot tell), {fails} failed \
         (relative error above {tolerance:e})",
        rows.len(),
        rows.len() - fails - unresolved
    );
}
