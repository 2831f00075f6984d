//! Goal: consistent units give the same dimensionless results. The loaded woven corner
//! (m = 1, no SMA, default payload) standing on the ground is solved in metres and again in
//! millimetres (lengths x 1000, bar stiffness N/m -> N/mm, hinge stiffness N m/rad ->
//! N mm/rad, forces in N unchanged): the displacements in mm are 1000 x those in m.

use activeweave::gait::relax_on_ground;
use activeweave::robot::Robot;
use activeweave::scene::Problem;

#[test]
fn the_loaded_corner_in_millimetres_is_the_corner_in_metres() {
    let problem = Problem::default_corner();
    let r = Robot::assemble(
        problem.robot.build().unwrap(),
        &[],
        &problem.load,
        &problem.solver.form_finding,
    )
    .unwrap();
    let settings = &problem.solver.equilibrium;
    let x0 = &r.rest.positions;
    let (si, _) = relax_on_ground(&r.model, x0, &r.feet, settings).unwrap();
    let s = 1000.0;
    let mut mm = r.model.clone();
    mm.nodes.iter_mut().for_each(|p| *p *= s);
    for b in &mut mm.bars {
        b.stiffness /= s;
        b.rest_length *= s;
    }
    mm.hinges.iter_mut().for_each(|h| h.stiffness *= s);
    let x0_mm: Vec<f64> = x0.iter().map(|v| v * s).collect();
    let (scaled, _) = relax_on_ground(&mm, &x0_mm, &r.feet, settings).unwrap();
    let u_si: Vec<f64> = si.positions.iter().zip(x0).map(|(x, x0)| x - x0).collect();
    let umax = u_si.iter().fold(0.0_f64, |m, u| m.max(u.abs()));
    assert!(umax > 1e-4, "the load must deform the corner: {umax}");
    let gap = scaled
        .positions
        .iter()
        .zip(&x0_mm)
        .zip(&u_si)
        .map(|((x, x0), u)| ((x - x0) / s - u).abs())
        .fold(0.0_f64, f64::max);
    assert!(gap <= 1e-6 * umax, "displacement gap {gap} m of {umax} m");
    // the energy is in N mm = 1e-3 J
    let e = (scaled.energy.strain() / s - si.energy.strain()).abs();
    assert!(e <= 1e-6 * si.energy.strain(), "{e}");
}
