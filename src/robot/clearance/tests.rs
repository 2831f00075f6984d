//! Tests of the clearance checks: the triangle predicates on constructed cases with known
//! answers and against a brute-force oracle, the broad phase against all pairs, and the
//! checks on the paper's woven corner (clear at rest; named violations when a node is
//! pushed through a face, an SMA is squeezed below its solid length, a hinge is folded).

use super::broad::{all_pairs, overlapping_pairs, Aabb};
use super::geometry::{separation_bound, triangle_distance, triangles_intersect, Triangle};
use super::*;
use crate::model::{Hinge, HingeKind, HingeLaw};
use crate::robot::Robot;
use crate::scene::{Problem, RobotSpec};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

fn shift(t: &Triangle, d: Vector3<f64>) -> Triangle {
    t.map(|p| p + d)
}

/// The right triangle `(0,0,0), (2,0,0), (0,2,0)` in the plane `z = 0`.
fn base() -> Triangle {
    [v(0.0, 0.0, 0.0), v(2.0, 0.0, 0.0), v(0.0, 2.0, 0.0)]
}

/// Both argument orders and all vertex rotations agree on the answer.
fn intersect(a: &Triangle, b: &Triangle) -> bool {
    let r = |t: &Triangle, k: usize| [t[k % 3], t[(k + 1) % 3], t[(k + 2) % 3]];
    let first = triangles_intersect(a, b);
    for k in 0..3 {
        assert_eq!(triangles_intersect(&r(a, k), b), first, "rotation {k} of a");
        assert_eq!(triangles_intersect(b, &r(a, k)), first, "swapped, rotation {k}");
    }
    first
}

#[test]
fn constructed_triangle_pairs_have_their_known_answers() {
    let t = base();
    // crossing: the plane x = 0.5 cuts t along y in [0, 1.5]; the other spans y in [-1, 0.5]
    let crossing = [v(0.5, 0.5, -1.0), v(0.5, 0.5, 1.0), v(0.5, -1.0, 0.0)];
    assert!(intersect(&t, &crossing));
    // coplanar overlapping, coplanar containing, coplanar apart
    let overlap = [v(1.0, 1.0, 0.0), v(-1.0, 1.0, 0.0), v(1.0, -1.0, 0.0)];
    assert!(intersect(&t, &overlap));
    let inner = [v(0.2, 0.2, 0.0), v(0.5, 0.2, 0.0), v(0.2, 0.5, 0.0)];
    assert!(intersect(&t, &inner) && intersect(&inner, &t));
    assert!(!intersect(&t, &shift(&overlap, v(2.0, 2.0, 0.0))));
    // touching: its vertical edge (1,1,-1)-(1,1,1) crosses the hypotenuse x + y = 2 of t at
    // (1,1,0), no vertex of either there; moved 1e-9 away along (1,1,0) it misses by
    // sqrt(2) 1e-9
    let touching = [v(1.0, 1.0, -1.0), v(1.0, 1.0, 1.0), v(2.0, 2.0, 0.0)];
    assert!(intersect(&t, &touching));
    let near = shift(&touching, v(1e-9, 1e-9, 0.0));
    assert!(!intersect(&t, &near));
    assert!((triangle_distance(&t, &near) - 2f64.sqrt() * 1e-9).abs() < 1e-15);
    // separated: straddles the plane of t but beyond the hypotenuse, 2 sqrt(2) away
    let apart = [v(3.0, 3.0, -1.0), v(3.0, 3.0, 1.0), v(4.0, 3.0, 0.0)];
    assert!(!intersect(&t, &apart));
    assert!((triangle_distance(&t, &apart) - 2.0 * 2f64.sqrt()).abs() < 1e-14);
    // each straddles the other's plane, disjoint intervals on the planes' line (x = 1.5,
    // z = 0: y in [0, 0.5] against [1.5, 3]); nearest points (1,1,0) and (1.5,1.5,0)
    let beside = [v(1.5, 1.5, -1.0), v(1.5, 1.5, 1.0), v(1.5, 3.0, 0.0)];
    assert!(!intersect(&t, &beside));
    assert!((triangle_distance(&t, &beside) - 0.5f64.sqrt()).abs() < 1e-14);
    // parallel planes
    assert!(!intersect(&t, &shift(&t, v(0.0, 0.0, 1.0))));
    assert_eq!(triangle_distance(&t, &shift(&t, v(0.0, 0.0, 1.0))), 1.0);
    assert!(!intersect(&t, &shift(&t, v(0.0, 0.0, 1e-9))));
    assert!((triangle_distance(&t, &shift(&t, v(0.3, 0.1, 1e-9))) - 1e-9).abs() < 1e-18);
}

/// `6 x` the signed volume of `(a, b, c, d)`.
fn volume(a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>, d: &Vector3<f64>) -> f64 {
    (b - a).cross(&(c - a)).dot(&(d - a))
}

/// The oracle: whether the segment `pq` crosses triangle `t`, by signed volumes (the ends
/// on opposite sides of its plane, the segment's line on the same side of all three edges).
fn segment_crosses(p: &Vector3<f64>, q: &Vector3<f64>, t: &Triangle) -> bool {
    let (a, b, c) = (&t[0], &t[1], &t[2]);
    let (sp, sq) = (volume(a, b, c, p), volume(a, b, c, q));
    if sp * sq > 0.0 {
        return false;
    }
    let e = [volume(p, q, a, b), volume(p, q, b, c), volume(p, q, c, a)];
    e.iter().all(|&x| x >= 0.0) || e.iter().all(|&x| x <= 0.0)
}

/// Two triangles in general position intersect iff an edge of one crosses the other.
fn oracle(a: &Triangle, b: &Triangle) -> bool {
    (0..3).any(|e| segment_crosses(&a[e], &a[(e + 1) % 3], b))
        || (0..3).any(|e| segment_crosses(&b[e], &b[(e + 1) % 3], a))
}

fn random_triangle(rng: &mut impl Rng, offset: f64) -> Triangle {
    std::array::from_fn(|_| Vector3::from_fn(|_, _| offset + rng.gen_range(0.0..1.0)))
}

#[test]
fn random_pairs_agree_with_the_edge_crossing_oracle() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
    let (mut hits, mut misses) = (0, 0);
    for case in 0..20_000 {
        let a = random_triangle(&mut rng, 0.0);
        let b = random_triangle(&mut rng, 0.2);
        let expected = oracle(&a, &b);
        assert_eq!(triangles_intersect(&a, &b), expected, "case {case}: {a:?} {b:?}");
        assert_eq!(triangles_intersect(&b, &a), expected, "case {case} swapped");
        if expected {
            hits += 1;
        } else {
            misses += 1;
        }
    }
    assert!(hits > 2000 && misses > 2000, "{hits} intersecting, {misses} apart");
}

#[test]
fn random_distances_agree_with_sampled_points() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let k = 24;
    let sample = |t: &Triangle| -> Vec<Vector3<f64>> {
        let mut pts = Vec::new();
        for i in 0..=k {
            for j in 0..=k - i {
                let (s, r) = (i as f64 / k as f64, j as f64 / k as f64);
                pts.push(t[0] + s * (t[1] - t[0]) + r * (t[2] - t[0]));
            }
        }
        pts
    };
    let mut checked = 0;
    while checked < 150 {
        let a = random_triangle(&mut rng, 0.0);
        let b = random_triangle(&mut rng, 0.9);
        if triangles_intersect(&a, &b) {
            continue;
        }
        let d = triangle_distance(&a, &b);
        assert!((d - triangle_distance(&b, &a)).abs() < 1e-15);
        let bound = separation_bound(&a, &b);
        assert!(bound <= d + 1e-15 && bound == separation_bound(&b, &a), "{bound} > {d}");
        let (pa, pb) = (sample(&a), sample(&b));
        let sampled = pa
            .iter()
            .flat_map(|p| pb.iter().map(move |q| (p - q).norm()))
            .fold(f64::INFINITY, f64::min);
        // every sample pair bounds the distance from above; the samples lie within
        // (longest edge) / k of every point of their triangle
        let h = (longest_edge(&a) + longest_edge(&b)) / k as f64;
        assert!(d <= sampled + 1e-12 && sampled - d <= h, "{d} against sampled {sampled}");
        checked += 1;
    }
}

#[test]
fn grid_broad_phase_finds_every_overlapping_box() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut boxes: Vec<Aabb> = (0..400)
        .map(|_| {
            let lo = Vector3::from_fn(|_, _| rng.gen_range(0.0..1.0));
            let size = Vector3::from_fn(|_, _| rng.gen_range(0.0..0.15));
            Aabb { lo, hi: lo + size }
        })
        .collect();
    let sorted = |mut p: Vec<(u32, u32)>| {
        p.sort_unstable();
        p
    };
    let pairs = sorted(overlapping_pairs(&boxes));
    assert!(pairs.len() > 50, "{} pairs", pairs.len());
    assert_eq!(pairs, all_pairs(&boxes));
    // one box over everything (the grid would need too many entries: all pairs instead),
    // a flat one and a far one
    boxes.push(Aabb { lo: v(-1.0, -1.0, -1.0), hi: v(2.0, 2.0, 2.0) });
    boxes.push(Aabb { lo: v(0.5, 0.0, 0.5), hi: v(0.5, 1.0, 0.5) });
    boxes.push(Aabb { lo: v(1e300, 0.0, 0.0), hi: v(1e300, 1.0, 1.0) });
    assert_eq!(sorted(overlapping_pairs(&boxes)), all_pairs(&boxes));
    // many boxes over everything: more than CELLS_PER_BOX entries per box, all pairs
    let mut crowd = boxes.clone();
    crowd.extend(std::iter::repeat_n(Aabb { lo: v(-1.0, -1.0, -1.0), hi: v(2.0, 2.0, 2.0) }, 300));
    assert_eq!(sorted(overlapping_pairs(&crowd)), all_pairs(&crowd));
    assert!(overlapping_pairs(&boxes[..1]).is_empty() && overlapping_pairs(&[]).is_empty());
}

fn corner_robot(m: usize) -> Robot {
    let mut problem = Problem::default_corner();
    if let RobotSpec::Corner(spec) = &mut problem.robot {
        spec.refinement = m;
    }
    problem.assemble_robot().unwrap()
}

#[test]
fn rest_shape_of_the_corner_is_clear() {
    let robot = corner_robot(1);
    let clearance = Clearance::new(&robot.weave);
    let s = 13e-3; // grid square side of the default ribbon (13 mm, no gap)
    assert_eq!(clearance.reach(), s);
    let x = robot.model.reference_positions();
    let found = clearance.inspect(&robot.model, &x).unwrap();
    assert!(found.is_clear(), "{:?}", found.violations());
    assert!(found.violations().is_empty());
    assert_eq!(robot.model.actuators.len(), 2);
    // non-adjacent triangles of a flat grid are at least one square side apart; the rest
    // shape's curvature changes that by a fraction
    let [a, b] = found.closest.expect("a pair within the reach");
    assert!(found.min_clearance > 0.5 * s && found.min_clearance < found.reach, "{found:?}");
    let t = clearance.triangles();
    assert!(!t[a].iter().any(|n| t[b].contains(n)));
    // serialises for the report
    let json = serde_json::to_value(&found).unwrap();
    assert_eq!(json["intersections"], serde_json::json!([]));
}

/// Node `(2, 2)` of face xy pushed 1 mm through the centroid of a triangle at node `(2, 2)` of
/// face zx: every triangle at the node (4 or 8, by the checkerboard of diagonals) crosses
/// that one, and nothing else crosses.
#[test]
fn a_node_pushed_through_the_opposite_face_is_named() {
    let robot = corner_robot(1);
    let w = &robot.weave;
    let clearance = Clearance::new(w);
    let mut x = robot.model.reference_positions();
    let node = w.face("xy").unwrap().node(2, 2).unwrap();
    let zx = w.faces.iter().position(|f| f.name == "zx").unwrap();
    let target_node = w.faces[zx].node(2, 2).unwrap();
    let target = (0..w.triangles.len())
        .find(|&t| w.triangle_faces[t] == zx && w.triangles[t].contains(&target_node))
        .unwrap();
    let p = w.triangles[target].map(|n| node_position(&x, n));
    let centroid = (p[0] + p[1] + p[2]) / 3.0;
    let normal = (p[1] - p[0]).cross(&(p[2] - p[0])).normalize();
    let side = normal.dot(&(node_position(&x, node) - centroid)).signum();
    let moved = centroid - side * 1e-3 * normal;
    x[3 * node..3 * node + 3].copy_from_slice(moved.as_slice());
    let found = clearance.inspect(&robot.model, &x).unwrap();
    let mut expected: Vec<[usize; 2]> = (0..w.triangles.len())
        .filter(|&t| w.triangles[t].contains(&node))
        .map(|t| [t.min(target), t.max(target)])
        .collect();
    expected.sort();
    assert!([4, 8].contains(&expected.len()), "{expected:?}");
    let got: Vec<[usize; 2]> = found.intersections.iter().map(|c| c.triangles).collect();
    assert_eq!(got, expected);
    assert_eq!(found.min_clearance, 0.0);
    assert_eq!(found.closest, Some(expected[0]));
    assert!(!found.is_clear());
    let c = &found.intersections[0];
    let (xy_side, zx_side) = if c.triangles[0] == target { (1, 0) } else { (0, 1) };
    assert_eq!([c.faces[xy_side].as_str(), c.faces[zx_side].as_str()], ["xy", "zx"]);
    assert_eq!(
        found.violations()[0],
        format!(
            "faces pass through each other: triangles {} (face {}, nodes {:?}) and {} (face {}, \
             nodes {:?})",
            c.triangles[0], c.faces[0], c.nodes[0], c.triangles[1], c.faces[1], c.nodes[1]
        )
    );
    // the same state by all pairs
    assert_eq!(clearance.inspect_all_pairs(&robot.model, &x).unwrap(), found);
}

#[test]
fn an_sma_squeezed_below_its_solid_length_is_named() {
    let robot = corner_robot(1);
    let clearance = Clearance::new(&robot.weave);
    let a = &robot.model.actuators[0];
    let solid = a.spring.active_coils * a.spring.wire_diameter;
    assert!((solid - 37.0 * 0.51e-3).abs() < 1e-15);
    let at = |fraction: f64| {
        // move the main node of the second end so that the end lies at `fraction * solid`
        // from the first end
        let mut x = robot.model.reference_positions();
        let [p, q] = a.end_positions(&x);
        let end = a.ends[1];
        let k = (0..end.len()).find(|&k| end.nodes()[k] == end.main_node()).unwrap();
        let delta = (p + (q - p) * (fraction * solid / (q - p).norm()) - q) / end.weights()[k];
        let n = end.main_node();
        for c in 0..3 {
            x[3 * n + c] += delta[c];
        }
        assert!((a.length(&x) - fraction * solid).abs() < 1e-12);
        clearance.inspect(&robot.model, &x).unwrap()
    };
    let short = at(0.9);
    assert_eq!(short.short_smas.len(), 1, "{:?}", short.short_smas);
    let s = &short.short_smas[0];
    assert_eq!((s.index, s.nodes), (0, a.main_nodes()));
    assert!((s.length - 0.9 * solid).abs() < 1e-12 && s.solid_length == solid);
    assert!(short.violations().iter().any(|m| m.starts_with(&format!(
        "SMA 0 (nodes {:?}) is shorter than its solid length: ",
        a.main_nodes()
    ))));
    assert!(at(1.01).short_smas.is_empty());
}

/// A hinge `[i, j, k, l]` on the axis `j = 0`, `k = e_x`, wing `i` at `(0.5, 1, 0)` and wing
/// `l` turned by `phi` from `i` about the axis.
fn one_hinge(phi: f64) -> (Model, Vec<f64>) {
    let mut m = Model::with_nodes(vec![
        v(0.5, 1.0, 0.0),
        v(0.0, 0.0, 0.0),
        v(1.0, 0.0, 0.0),
        v(0.5, phi.cos(), phi.sin()),
    ]);
    m.hinges.push(Hinge {
        nodes: [0, 1, 2, 3],
        stiffness: 1.0,
        rest_angle: PI,
        kind: HingeKind::Generic,
        law: HingeLaw::Linear,
    });
    let x = m.reference_positions();
    (m, x)
}

#[test]
fn a_hinge_folded_onto_itself_is_named() {
    let c = Clearance::from_triangles(&[[0, 1, 2], [1, 2, 3]], vec!["sheet".into()], &[0, 0])
        .with_reach(1.0)
        .unwrap();
    let two = 2f64.to_radians();
    let mut sides = Vec::new();
    for phi in [two, -two] {
        let (m, x) = one_hinge(phi);
        let found = c.inspect(&m, &x).unwrap();
        assert_eq!(found.folded_hinges.len(), 1, "phi {phi}");
        let h = &found.folded_hinges[0];
        assert_eq!((h.index, h.nodes), (0, [0, 1, 2, 3]));
        assert!((h.fold - two).abs() < 1e-12, "{h:?}");
        assert!((h.angle - m.hinges[0].angle(&x).unwrap()).abs() == 0.0);
        sides.push(h.angle < PI);
        assert!(found.intersections.is_empty() && found.closest.is_none(), "neighbours");
        assert!(found.violations()[0].starts_with("hinge 0 (nodes [0, 1, 2, 3]) folds onto itself"));
    }
    assert_eq!(sides, [true, false], "one fold near 0, the other near 2 pi");
    // 10 degrees apart, flat, and within a tolerance of 1 degree: not folded
    for (phi, c) in [
        (10.0, c.clone()),
        (180.0, c.clone()),
        (2.0, c.with_fold_tolerance(1f64.to_radians()).unwrap()),
    ] {
        let (m, x) = one_hinge(f64::to_radians(phi));
        assert!(c.inspect(&m, &x).unwrap().is_clear(), "phi {phi}");
    }
    // wing l on the axis line: collapsed
    let (mut m, _) = one_hinge(0.0);
    m.nodes[3] = v(0.5, 0.0, 0.0);
    let x = m.reference_positions();
    let found = Clearance::from_triangles(&[], vec![], &[]).inspect(&m, &x).unwrap();
    assert_eq!(found.collapsed_hinges.len(), 1);
    assert_eq!(found.collapsed_hinges[0].what, "wing node l lies on the axis line");
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let (m, x) = one_hinge(1.0);
    let c = Clearance::from_triangles(&[[0, 1, 2], [0, 2, 9]], vec![], &[]);
    assert_eq!(
        c.inspect(&m, &x[..11]).unwrap_err(),
        ClearanceError::WrongLength { found: 11, expected: 12 }
    );
    let mut bad = x.clone();
    bad[7] = f64::NAN;
    assert_eq!(c.inspect(&m, &bad).unwrap_err(), ClearanceError::NonFinite { node: 2 });
    assert_eq!(
        c.inspect(&m, &x).unwrap_err().to_string(),
        "triangle 1 names node 9, but the model has 4 nodes"
    );
    assert!(c.clone().with_reach(f64::NAN).is_err() && c.with_fold_tolerance(-1.0).is_err());
    // a zero-area triangle and a far, huge one: reported / handled, no panic
    let mut far = m.clone();
    far.nodes.extend([v(1e150, 0.0, 0.0), v(0.0, 1e150, 0.0), v(0.0, 0.0, 1e150)]);
    let c = Clearance::from_triangles(&[[0, 1, 2], [1, 2, 2], [4, 5, 6]], vec![], &[0, 0, 0])
        .with_reach(1.0)
        .unwrap();
    let found = c.inspect(&far, &far.reference_positions()).unwrap();
    assert_eq!(found.flat_triangles.len(), 1);
    assert_eq!((found.flat_triangles[0].index, found.flat_triangles[0].face.as_str()), (1, "#0"));
    assert!(found.intersections.is_empty() && found.closest.is_none(), "{found:?}");
    assert_eq!(found.min_clearance, 1.0);
}

/// At refinement 2 the grid finds what all pairs find: at rest, and with every node moved
/// at random by up to a sub-square side (many crossings).
#[test]
fn broad_phase_equals_all_pairs_on_the_corner_at_refinement_2() {
    let robot = corner_robot(2);
    let clearance = Clearance::new(&robot.weave);
    let rest = robot.model.reference_positions();
    let grid = clearance.inspect(&robot.model, &rest).unwrap();
    let all = clearance.inspect_all_pairs(&robot.model, &rest).unwrap();
    assert!(grid.is_clear() && grid.closest.is_some(), "{:?}", grid.violations());
    assert_eq!(grid.min_clearance, all.min_clearance);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    let s = 6.5e-3;
    let shaken: Vec<f64> = rest.iter().map(|p| p + s * rng.gen_range(-1.0..1.0)).collect();
    let grid = clearance.inspect(&robot.model, &shaken).unwrap();
    let all = clearance.inspect_all_pairs(&robot.model, &shaken).unwrap();
    assert!(grid.intersections.len() > 10, "{}", grid.intersections.len());
    assert_eq!(grid.intersections, all.intersections);
    assert_eq!(grid.min_clearance, 0.0);
    // smaller moves: no crossing, the same clearance
    let nudged: Vec<f64> = rest.iter().map(|p| p + 0.05 * s * rng.gen_range(-1.0..1.0)).collect();
    let grid = clearance.inspect(&robot.model, &nudged).unwrap();
    let all = clearance.inspect_all_pairs(&robot.model, &nudged).unwrap();
    assert!(grid.intersections.is_empty() && grid.min_clearance > 0.0);
    assert_eq!(grid.min_clearance, all.min_clearance);
}

/// `cargo test --release --lib clearance_timing -- --ignored --nocapture`: the median and
/// the fastest of 200 inspections of the rest shape at m = 1 and m = 4.
#[test]
#[ignore = "timing of 200 inspections at m = 1 and m = 4 (seconds); --ignored --nocapture"]
fn clearance_timing() {
    for m in [1, 4] {
        let robot = corner_robot(m);
        let clearance = Clearance::new(&robot.weave);
        let x = robot.model.reference_positions();
        let mut times = Vec::new();
        let mut found = None;
        for _ in 0..200 {
            let start = std::time::Instant::now();
            found = Some(clearance.inspect(&robot.model, &x).unwrap());
            times.push(start.elapsed().as_secs_f64());
        }
        times.sort_by(f64::total_cmp);
        let found = found.unwrap();
        println!(
            "m = {m}: {} triangles, {} hinges: inspect median {:.3} ms, fastest {:.3} ms; clear \
             {}, min clearance {} m",
            clearance.triangles().len(),
            robot.model.hinges.len(),
            times[100] * 1e3,
            times[0] * 1e3,
            found.is_clear(),
            found.min_clearance
        );
        assert!(found.is_clear() && found.min_clearance > 0.0, "the rest shape is clear");
    }
}
