//! Convergence under mesh refinement (issue 31, item 2): for the paper's corner, the three
//! optimized corners of docs/optimization.md and the four modular robots, the rest apex, the
//! loaded apex, the periodic step and the stability margin (corner), or the step and the
//! stiff/flexible ratio (robots), at refinements 1 to M, with the Richardson order of the
//! three finest levels (none where they are not monotone).
//! Run: `cargo run --release --example step_convergence -- [corner|robots] [M] [one|two]`
//! (defaults: corner, 6, one). Prints markdown tables; a failed walk prints its reason; the
//! margin is computed up to 4000 DOF (its dense eigen solve).

use activeweave::numeric::richardson::Richardson;
use activeweave::robot::{rest_modes, walk, HoleRef, StiffRule};
use activeweave::scene::{Problem, RobotSpec};
use activeweave::sensitivity::Functional;
use activeweave::weave::Diagonals;
use std::path::Path;

/// A quantity of one level: a value, or the reason there is none.
type Cell = Result<f64, String>;

fn with_pattern(mut p: Problem, m: usize, d: Diagonals) -> Problem {
    p.robot = p.robot.with_refinement(m);
    match &mut p.robot {
        RobotSpec::Corner(c) => c.diagonals = d,
        RobotSpec::Cube(c) => c.weave.diagonals = d,
        RobotSpec::Walker(l) | RobotSpec::Crawler(l) | RobotSpec::Dog(l) => l.weave.diagonals = d,
    }
    p
}

fn corner_design(from: [f64; 2], to: [f64; 2]) -> Problem {
    let mut p = Problem::default_corner();
    p.actuators[0].from = HoleRef { face: "xy".into(), at: from };
    p.actuators[0].to = HoleRef { face: "zx".into(), at: to };
    p
}

/// `(step, loaded apex, stability margin)` at `payload`, in mm, mm and N/m.
fn walk_at(p: &Problem, payload: f64) -> [Cell; 3] {
    let mut p = p.clone();
    p.load.payload = payload;
    let robot = match p.assemble_robot() {
        Ok(r) => r,
        Err(e) => return [Err(e.to_string()), Err(String::new()), Err(String::new())],
    };
    match walk(&robot, &p.gait, &p.solver.equilibrium) {
        Ok(w) => {
            let apex = robot.weave.node("apex").map(|a| w.loaded.positions[3 * a + 2] * 1e3);
            // the margin's dense eigen solve grows as DOF^3: up to 4000 DOF (m = 4)
            let margin = match robot.model.dof_count() {
                n if n <= 4000 => Ok(Functional::StabilityMargin.of(&robot, &p.gait, &w)),
                _ => Err(String::new()),
            };
            [Ok(w.motion().step * 1e3), apex.map_err(|e| e.to_string()), margin]
        }
        Err(e) => [Err(short(&e.to_string())), Err(String::new()), Err(String::new())],
    }
}

fn short(e: &str) -> String {
    let cut = e.find(|c: char| c.is_ascii_digit()).unwrap_or(e.len()).min(70);
    format!("typed: {}", e[..cut].trim_end())
}

fn cell(c: &Cell, digits: usize) -> String {
    match c {
        Ok(v) => format!("{v:.digits$}"),
        Err(e) if e.is_empty() => "-".into(),
        Err(e) => e.clone(),
    }
}

/// The Richardson order and the finest level's estimated error of a column.
fn order(levels: &[usize], column: &[Cell]) -> String {
    let n = column.len();
    if n < 3 {
        return "-".into();
    }
    let values: Vec<f64> =
        column[n - 3..].iter().map(|c| *c.as_ref().unwrap_or(&f64::NAN)).collect();
    let r = Richardson::new(&levels[n - 3..], &values, None);
    match (r.order, r.errors.last().copied().flatten()) {
        (Some(p), Some(e)) => format!("p = {p:.2}, e = {e:+.2e}"),
        _ => "not monotone".into(),
    }
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map_or("corner", String::as_str).to_string();
    let max: usize = args.get(2).map_or(Ok(6), |s| s.parse())?;
    let pattern = match args.get(3).map(String::as_str) {
        Some("two") => Diagonals::Two,
        _ => Diagonals::One,
    };
    faer::set_global_parallelism(faer::Par::Seq);
    let levels: Vec<usize> = (1..=max).collect();
    if which == "corner" {
        let designs = [
            ("paper xy [0, 3] - zx [1, 2]", Problem::default_corner()),
            ("20 x optimum", corner_design([1.234, 2.588], [1.141, 2.505])),
            ("70 x optimum", corner_design([1.360, 2.118], [0.379, 2.512])),
            ("worst-of optimum", corner_design([1.211, 1.998], [0.528, 2.327])),
        ];
        println!("| design | m | rest apex (mm) | apex 20 x (mm) | apex 70 x (mm) | step 0 x (mm) | step 20 x (mm) | step 70 x (mm) | margin 20 x (N/m) |");
        println!("|---|---|---|---|---|---|---|---|---|");
        for (name, base) in designs {
            let mut columns: Vec<Vec<Cell>> = vec![Vec::new(); 7];
            for &m in &levels {
                let p = with_pattern(base.clone(), m, pattern);
                let rest = p
                    .assemble_robot()
                    .map(|r| r.rest.height * 1e3)
                    .map_err(|e| short(&e.to_string()));
                let [s0, _, _] = walk_at(&p, 0.0);
                let [s20, a20, g20] = walk_at(&p, 20.0);
                let [s70, a70, _] = walk_at(&p, 70.0);
                let row = [rest, a20, a70, s0, s20, s70, g20];
                println!(
                    "| {name} | {m} | {} | {} | {} | {} | {} | {} | {} |",
                    cell(&row[0], 3),
                    cell(&row[1], 3),
                    cell(&row[2], 3),
                    cell(&row[3], 4),
                    cell(&row[4], 4),
                    cell(&row[5], 4),
                    cell(&row[6], 2)
                );
                for (c, v) in columns.iter_mut().zip(row) {
                    c.push(v);
                }
            }
            let orders: Vec<String> = columns.iter().map(|c| order(&levels, c)).collect();
            println!("| {name} | order | {} |", orders.join(" | "));
        }
        return Ok(());
    }
    println!("| robot | m | step 0 x (mm) | step 20 x (mm) | stiff/flexible ratio |");
    println!("|---|---|---|---|---|");
    for robot in ["walker", "crawler", "dog", "cube"] {
        let base = Problem::read(Path::new(&format!("problems/woven_{robot}.toml")))?;
        let mut columns: Vec<Vec<Cell>> = vec![Vec::new(); 3];
        for &m in &levels {
            let p = with_pattern(base.clone(), m, pattern);
            let [s0, _, _] = walk_at(&p, 0.0);
            let [s20, _, _] = walk_at(&p, 20.0);
            let ratio = p
                .assemble_robot()
                .map_err(|e| e.to_string())
                .and_then(|r| {
                    rest_modes(&r, None, StiffRule::WorkConjugate).map_err(|e| e.to_string())
                })
                .map(|modes| modes.analysis.stiff_to_flexible_ratio)
                .map_err(|e| short(&e));
            let row = [s0, s20, ratio];
            println!(
                "| {robot} | {m} | {} | {} | {} |",
                cell(&row[0], 4),
                cell(&row[1], 4),
                row[2].as_ref().map_or_else(|e| e.clone(), |r| format!("{r:.4e}"))
            );
            for (c, v) in columns.iter_mut().zip(row) {
                c.push(v);
            }
        }
        let orders: Vec<String> = columns.iter().map(|c| order(&levels, c)).collect();
        println!("| {robot} | order | {} |", orders.join(" | "));
    }
    Ok(())
}
