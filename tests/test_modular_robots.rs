//! Goal: the paper's modular robots (Tu & Filipov, "Corner-Based Modular Design"): the woven
//! cube, walker, crawler and dog, built from woven faces with the corner's ribbon and
//! calibration: their geometry and placement.
//! Checks: counts by formula (Euler characteristic of the surface), no duplicate nodes, no
//! zero-length bars, well-formed hinges, exact ribbon masses, six zero modes of the free-free
//! rest Hessian, placement on N >= 3 feet (and agreement with the corner's three-feet rule).
//! Their steps are in `test_robot_steps.rs`.

mod common;

use activeweave::model::{node_position, Assembler, BarKind, DofMap};
use activeweave::robot::{placement, Robot};
use activeweave::scene::Problem;
use activeweave::weave::{
    build_corner, build_cube, build_legged, CornerSpec, CubeSpec, Diagonals, LegLayout, LeggedSpec,
    SideHinges, Weave, WeaveSpec,
};
use common::{robot_problem as problem, MODULAR_ROBOTS as ROBOTS};
use std::collections::{HashMap, HashSet};
use std::f64::consts::PI;

const LAYOUTS: [(&str, LegLayout); 3] =
    [("walker", LegLayout::WALKER), ("crawler", LegLayout::CRAWLER), ("dog", LegLayout::DOG)];

fn assemble(problem: &Problem) -> Robot {
    problem.assemble_robot().unwrap()
}

/// Counts of a triangulated surface of `s` sub-squares, `bd` boundary sub-edges and Euler
/// characteristic `chi`: every sub-square has 4 sides, interior sides are shared, so
/// `R = (4 s + bd) / 2` ribbon bars; pattern One has one diagonal and two triangles per
/// sub-square, `V - E + F = chi` gives `V = chi + s + bd / 2`; pattern Two adds a centre, four
/// half-diagonals and four triangles per sub-square. Bending hinges: two (paired) or one per
/// interior ribbon bar; a twisting hinge per shear bar.
fn check_counts(
    w: &Weave,
    s: usize,
    bd: usize,
    chi: i64,
    d: Diagonals,
    sh: SideHinges,
    what: &str,
) {
    let c = w.element_counts();
    let two = d == Diagonals::Two;
    let ribbon = (4 * s + bd) / 2;
    let nodes = chi + (s + bd / 2) as i64 + if two { s as i64 } else { 0 };
    assert_eq!(c.nodes as i64, nodes, "{what}: nodes");
    assert_eq!(c.ribbon_bars, ribbon, "{what}: ribbon bars");
    assert_eq!(c.shear_bars, if two { 4 * s } else { s }, "{what}: shear bars");
    assert_eq!(c.triangles, if two { 4 * s } else { 2 * s }, "{what}: triangles");
    let per_side = if sh == SideHinges::Paired { 2 } else { 1 };
    assert_eq!(c.bending_hinges, per_side * (ribbon - bd), "{what}: bending hinges");
    assert_eq!(c.twisting_hinges, c.shear_bars, "{what}: twisting hinges");
}

fn weave_spec(m: usize, d: Diagonals, sh: SideHinges) -> WeaveSpec {
    WeaveSpec { refinement: m, diagonals: d, side_hinges: sh, ..Default::default() }
}

#[test]
fn counts_match_formulas() {
    for m in [1, 2] {
        for d in [Diagonals::One, Diagonals::Two] {
            for sh in [SideHinges::Paired, SideHinges::TriangleWings] {
                // the cube: a closed surface (chi = 2), 6 (n m)^2 sub-squares, no boundary;
                // its node count is also (N + 1)^3 - (N - 1)^3
                for n in [2, 4] {
                    let w = build_cube(&CubeSpec {
                        squares: n,
                        weave: weave_spec(m, d, sh),
                        ..Default::default()
                    })
                    .unwrap();
                    let big_n = n * m;
                    check_counts(
                        &w,
                        6 * big_n * big_n,
                        0,
                        2,
                        d,
                        sh,
                        &format!("cube n={n} m={m} {d:?} {sh:?}"),
                    );
                    let centres = if d == Diagonals::Two { 6 * big_n * big_n } else { 0 };
                    assert_eq!(
                        w.model.node_count(),
                        (big_n + 1).pow(3) - (big_n - 1).pow(3) + centres
                    );
                }
                // the legged robots: an open-bottom box (a disk) with legs; each tube leg adds a hole
                for (name, layout) in LAYOUTS {
                    for closed in [false, true] {
                        let spec = LeggedSpec {
                            closed_legs: closed,
                            weave: weave_spec(m, d, sh),
                            ..Default::default()
                        };
                        let w = build_legged(&spec, layout).unwrap();
                        let s = spec.squares(layout) * m * m;
                        let bd = spec.boundary_length(layout) * m;
                        check_counts(
                            &w,
                            s,
                            bd,
                            spec.euler_characteristic(layout),
                            d,
                            sh,
                            &format!("{name} closed={closed} m={m} {d:?} {sh:?}"),
                        );
                    }
                }
            }
        }
    }
    // The default robots by hand (m = 1, pattern One, paired side hinges):
    // cube: 6 * 16 + 2 = 98 nodes; 12 * 16 = 192 ribbon bars + 96 diagonals = 288 bars;
    //   2 * 192 bending + 96 twisting = 480 hinges.
    // walker (A = B = 6, h_b = 1, h_l = 3, w = 2, two closed wide legs of (2 B + 2 w) h_l = 48
    //   squares): S = 36 + 24 + 96 = 156 squares, boundary 24 + 2 * 12 = 48, chi = -1:
    //   179 nodes, 336 + 156 = 492 bars, 2 * (336 - 48) + 156 = 732 hinges.
    // dog (h_b = 3, four closed corner legs of 4 w h_l = 24 squares): S = 36 + 72 + 96 = 204,
    //   boundary 24 + 4 * 8 = 56, chi = -3: 229 nodes, 436 + 204 = 640 bars,
    //   2 * (436 - 56) + 204 = 964 hinges.
    // crawler (h_b = 1, a closed wide front leg, two closed back corner legs): S = 156,
    //   boundary 24 + 12 + 2 * 8 = 52, chi = -2: 180 nodes, 338 + 156 = 494 bars, 728 hinges.
    let expect = [
        ("cube", (98, 288, 480)),
        ("walker", (179, 492, 732)),
        ("crawler", (180, 494, 728)),
        ("dog", (229, 640, 964)),
    ];
    for (robot, (n, b, h)) in expect {
        let w = problem(robot).robot.build().unwrap();
        assert_eq!(
            (w.model.node_count(), w.model.bars.len(), w.model.hinges.len()),
            (n, b, h),
            "{robot}"
        );
    }
}

fn check_well_formed(w: &Weave, what: &str) {
    let model = &w.model;
    model.validate().expect("model validates");
    let x = model.reference_positions();
    // no duplicate nodes: exact keys on the lattice of half sub-squares
    let h = 0.5 * w.calibration.square_side / w.calibration.refinement as f64;
    let mut seen = HashMap::new();
    for (i, p) in model.nodes.iter().enumerate() {
        let key = p.map(|c| (c / h).round() as i64);
        assert!((p - key.map(|k| k as f64 * h)).norm() < 1e-12, "{what}: node {i} off the lattice");
        assert!(seen.insert(key, i).is_none(), "{what}: duplicate node {i}");
    }
    // no zero-length bars, every bar stress-free and stiff
    for b in &model.bars {
        assert!(
            b.length(&x) > 0.9 * h && b.length(&x) == b.rest_length && b.stiffness > 0.0,
            "{what}: bar {:?}",
            b.nodes
        );
    }
    // every triangle edge is a bar, every bar is in one or two triangles
    let mut tri_count: HashMap<[usize; 2], usize> = HashMap::new();
    for t in &w.triangles {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            *tri_count.entry([a.min(b), a.max(b)]).or_default() += 1;
        }
    }
    assert_eq!(tri_count.len(), model.bars.len(), "{what}: every triangle edge is a bar");
    let bars: HashSet<[usize; 2]> = model.bars.iter().map(|b| b.nodes).collect();
    for b in &bars {
        assert!((1..=2).contains(&tri_count[b]), "{what}: bar {b:?}");
    }
    // hinges: four distinct nodes, axis an interior bar, wings joined to the axis, a defined
    // trivial angle (flat pi or a right-angle fold 3 pi / 2 seen from outside), rest angle pi
    let mut per_axis: HashMap<[usize; 2], usize> = HashMap::new();
    for (e, hg) in model.hinges.iter().enumerate() {
        let [i, j, k, l] = hg.nodes;
        let mut d = hg.nodes;
        d.sort_unstable();
        assert!(d.windows(2).all(|p| p[0] != p[1]), "{what}: hinge {e} repeats a node");
        let axis = [j.min(k), j.max(k)];
        assert_eq!(tri_count.get(&axis), Some(&2), "{what}: hinge {e} not on an interior bar");
        *per_axis.entry(axis).or_default() += 1;
        let joined = |n: usize| [j, k].iter().any(|&a| bars.contains(&[n.min(a), n.max(a)]));
        assert!(joined(i) && joined(l), "{what}: hinge {e}: wings not next to the axis");
        let theta = hg.angle(&x).expect("well-defined angle");
        assert!(
            (theta - PI).abs() < 1e-12 || (theta - 1.5 * PI).abs() < 1e-12,
            "{what}: hinge {e}: {theta}"
        );
        assert!(hg.stiffness > 0.0 && hg.rest_angle == PI);
    }
    for (axis, &c) in &tri_count {
        if c == 2 {
            let kind = model.bars.iter().find(|b| b.nodes == *axis).unwrap().kind;
            let per_bar =
                if kind == BarKind::Ribbon && w.calibration.side_hinges == SideHinges::Paired {
                    2
                } else {
                    1
                };
            assert_eq!(per_axis.get(axis), Some(&per_bar), "{what}: interior bar {axis:?}");
        }
    }
    // every named set is non-empty and in range, the four feet are single nodes
    for (name, nodes) in &w.sets {
        assert!(
            !nodes.is_empty() && nodes.iter().all(|&n| n < model.node_count()),
            "{what}: set {name}"
        );
    }
    for f in ["foot_front_left", "foot_front_right", "foot_back_left", "foot_back_right", "apex"] {
        assert_eq!(w.set(f).unwrap().len(), 1, "{what}: {f}");
    }
}

#[test]
fn meshes_are_well_formed_with_exact_masses() {
    for m in [1, 2] {
        for d in [Diagonals::One, Diagonals::Two] {
            let cube =
                CubeSpec { weave: weave_spec(m, d, SideHinges::Paired), ..Default::default() };
            let w = build_cube(&cube).unwrap();
            check_well_formed(&w, &format!("cube m={m} {d:?}"));
            // 24 whole ribbons (splice overlaps included) plus the actuation kit
            let mass: f64 = w.model.masses.iter().sum();
            assert!(
                (mass - cube.ribbon_mass() - cube.extra_mass).abs() < 1e-12 * mass,
                "cube mass {mass}"
            );
            assert_eq!(cube.ribbon_count(), 24);
            for (name, layout) in LAYOUTS {
                let spec = LeggedSpec {
                    weave: weave_spec(m, d, SideHinges::Paired),
                    ..Default::default()
                };
                let w = build_legged(&spec, layout).unwrap();
                check_well_formed(&w, &format!("{name} m={m} {d:?}"));
                // two ribbon layers over the woven area
                let r = &spec.weave.ribbon;
                let woven = spec.squares(layout) as f64
                    * r.square_side().powi(2)
                    * 2.0
                    * r.density
                    * r.thickness
                    * r.width
                    / r.square_side();
                let mass: f64 = w.model.masses.iter().sum();
                assert!(
                    (mass - woven - spec.extra_mass).abs() < 1e-12 * mass,
                    "{name} mass {mass} vs {woven}"
                );
            }
        }
    }
}

#[test]
fn free_free_rest_shapes_have_exactly_six_zero_modes() {
    for robot in ROBOTS {
        let p = problem(robot);
        let r = assemble(&p);
        let model = &r.weave.model;
        let asm = Assembler::new(model, DofMap::all_free(model.dof_count()));
        let mut v = asm.new_values();
        asm.hessian(model, &r.rest.positions, &mut v).unwrap();
        let ev = asm.dense(&v).self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
        let mut ev: Vec<f64> = ev.to_vec();
        ev.sort_by(f64::total_cmp);
        let top = *ev.last().unwrap();
        // rigid modes at round-off (about 1e-16 of the largest), the first elastic one at least
        // 1e-8 of it (the crawler's is 1e-7: its front and back legs differ)
        let zeros = ev.iter().filter(|e| e.abs() < 1e-12 * top).count();
        assert_eq!(zeros, 6, "{robot}: lowest eigenvalues {:?}", &ev[..9]);
        assert!(ev[6] > 1e-8 * top, "{robot}: first elastic eigenvalue {} vs top {top}", ev[6]);
        println!("{robot}: first elastic eigenvalue {:.4e}, largest {top:.4e}", ev[6]);
    }
}

#[test]
fn robots_stand_on_all_their_feet() {
    for robot in ROBOTS {
        let r = assemble(&problem(robot));
        let x = &r.rest.positions;
        let at = |s: &str| node_position(x, r.weave.node(s).unwrap());
        let (fl, fr, bl, br) = (
            at("foot_front_left"),
            at("foot_front_right"),
            at("foot_back_left"),
            at("foot_back_right"),
        );
        // four feet of a mirror-symmetric robot are coplanar: the best-fit plane is z = 0
        for f in [fl, fr, bl, br] {
            assert!(f.z.abs() < 1e-9, "{robot}: foot at {f:?}");
        }
        assert!(r.rest.feet_off_plane < 1e-9 && r.rest.height > 0.0);
        // front feet toward +x, left feet at y > 0, mirror images about the x-z plane
        assert!(fl.x > 0.0 && bl.x < 0.0 && fl.y > 0.0 && bl.y > 0.0, "{robot}");
        assert!(
            (fl.y + fr.y).abs() < 1e-9 && (fl.x - fr.x).abs() < 1e-9 && (bl.y + br.y).abs() < 1e-9
        );
        // the feet centroid at the origin
        assert!(((fl + fr + bl + br) / 4.0).xy().norm() < 1e-12);
        // the same for the trivial shape
        let t = &r.rest.trivial_positions;
        assert!(["foot_front_left", "foot_back_right"]
            .iter()
            .all(|f| t[3 * r.weave.node(f).unwrap() + 2].abs() < 1e-12));
    }
}

#[test]
fn general_placement_reproduces_the_corner_rule() {
    // the corner, its feet renamed so that the N-feet rule places it instead of Weave::placement
    let w = build_corner(&CornerSpec::default()).unwrap();
    let mut renamed = w.clone();
    for (old, new) in [
        ("foot_front", "foot_front_tip"),
        ("foot_back_left", "foot_back_a"),
        ("foot_back_right", "foot_back_b"),
    ] {
        let nodes = renamed.sets.remove(old).unwrap();
        renamed.sets.insert(new.to_string(), nodes);
    }
    let x = w.model.reference_positions();
    let a = w.placement(&x).unwrap();
    let b = placement(&renamed, &x).unwrap();
    assert!(
        (a.rotation - b.rotation).norm() < 1e-12 && (a.translation - b.translation).norm() < 1e-14,
        "{a:?} vs {b:?}"
    );
    // and the corner itself still goes through Weave::placement, bit for bit
    assert_eq!(placement(&w, &x).unwrap(), a);
}
