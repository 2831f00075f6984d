//! Tests of the charts: files in both formats, robustness to awkward data, exact error messages.

use std::path::{Path, PathBuf};

use super::axis::{equal_aspect, log_padded, padded, Axis};
use super::canvas;
use super::*;

const PNG_MAGIC: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];

/// A fresh, unique scratch directory for one test.
fn scratch(test: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("activeweave-io-plot-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Checks a written PNG (magic bytes and IHDR size) and returns its length.
fn check_png(path: &Path, (w, h): (u32, u32)) -> usize {
    let bytes = std::fs::read(path).unwrap();
    assert!(bytes.len() > 100, "{}", path.display());
    assert_eq!(bytes[..8], PNG_MAGIC);
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    assert_eq!((be(16), be(20)), (w, h));
    bytes.len()
}

/// Checks a written SVG contains the svg element and every `text`, and returns it.
fn check_svg(path: &Path, texts: &[&str]) -> String {
    let svg = std::fs::read_to_string(path).unwrap();
    assert!(svg.contains("<svg"));
    // plotters writes `<text ...>\nCONTENT\n</text>`.
    let found: Vec<&str> = svg
        .split("<text")
        .skip(1)
        .filter_map(|t| t.split_once('>')?.1.split_once("</text>").map(|(c, _)| c.trim()))
        .collect();
    for t in texts {
        assert!(found.contains(t), "{t} missing from {}: {found:?}", path.display());
    }
    svg
}

fn two_series() -> Vec<Series> {
    let k: Vec<(f64, f64)> =
        (0..20).map(|i| (f64::from(i) * 0.1, (f64::from(i) * 0.3).sin() * 1e-3)).collect();
    vec![
        Series::new("stretching", k.clone()),
        Series::new("bending", k.iter().map(|&(x, y)| (x, 2e-3 - y)).collect()),
    ]
}

#[test]
fn line_plot_writes_png_and_svg_with_legend() {
    let dir = scratch("line");
    let spec = PlotSpec::new("Step size", "load (N)", "step (m)");
    line_plot(&dir.join("a.png"), &spec, &two_series()).unwrap();
    check_png(&dir.join("a.png"), (800, 600));
    line_plot(&dir.join("a.SVG"), &spec, &two_series()).unwrap();
    check_svg(&dir.join("a.SVG"), &["stretching", "bending", "Step size", "load (N)", "step (m)"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn line_plot_survives_awkward_data() {
    let dir = scratch("awkward");
    let spec = PlotSpec { width: 400, height: 300, ..PlotSpec::default() };
    let cases: Vec<(&str, Vec<(f64, f64)>)> = vec![
        ("single", vec![(1.0, 2.0)]),
        ("equal", vec![(0.0, 3.0), (1.0, 3.0), (2.0, 3.0)]),
        ("zeros", vec![(0.0, 0.0), (0.0, 0.0)]),
        ("nan", vec![(0.0, 1.0), (1.0, f64::NAN), (f64::INFINITY, 2.0), (3.0, 0.5), (4.0, 0.7)]),
        ("tiny", vec![(0.0, 1e-9), (1e-6, 3e-9)]),
        ("huge", vec![(0.0, 1e12), (1.0, -3e12)]),
        ("subnormal", vec![(0.0, 1e-320), (1e-310, 3e-320)]),
        ("extreme", vec![(-1e300, 1e300), (1e300, -1e300)]),
    ];
    for (name, points) in cases {
        let path = dir.join(format!("{name}.png"));
        line_plot(&path, &spec, &[Series::new(name, points.clone())]).unwrap();
        check_png(&path, (400, 300));
        let log = PlotSpec { log_y: true, ..spec.clone() };
        let svg = dir.join(format!("{name}-log.svg"));
        let with_positive = [Series::new(name, points), Series::new("", vec![(0.5, 10.0)])];
        line_plot(&svg, &log, &with_positive).unwrap();
        // A series without a point y > 0 has nothing to show on a log axis, not even a legend.
        let has_positive = with_positive[0].points.iter().any(|p| p.1 > 0.0 && p.1.is_finite());
        let expected: &[&str] = if has_positive { &[name] } else { &[] };
        check_svg(&svg, expected);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn line_plot_without_drawable_points_is_an_error() {
    let dir = scratch("nodata");
    let path = dir.join("x.png");
    let nan =
        [Series::new("a", vec![(f64::NAN, 1.0), (0.0, f64::INFINITY)]), Series::new("b", vec![])];
    let e = line_plot(&path, &PlotSpec::default(), &nan).unwrap_err();
    assert_eq!(e.to_string(), "nothing to plot: no series has a finite point");
    let overflow = [Series::new("a", vec![(0.0, -f64::MAX), (1.0, f64::MAX)])];
    let e = line_plot(&path, &PlotSpec::default(), &overflow).unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid input: data range -1.7976931348623157e308 to 1.7976931348623157e308 is too large to plot"
    );
    let e = line_plot(&path, &PlotSpec::default(), &[]).unwrap_err();
    assert_eq!(e.to_string(), "nothing to plot: no series has a finite point");
    let log = PlotSpec { log_y: true, ..PlotSpec::default() };
    let e = line_plot(&path, &log, &[Series::new("a", vec![(0.0, 0.0), (1.0, -1.0)])]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "nothing to plot: no series has a finite point with y > 0 for the logarithmic y axis"
    );
    assert!(!path.exists(), "no file is created for invalid data");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bar_chart_writes_stacked_energy_split() {
    let dir = scratch("bars");
    let modes: Vec<String> = (1..=6).map(|i| format!("mode {i}")).collect();
    let bending = vec![0.9, 0.75, 0.6, 0.2, 0.05, f64::NAN];
    let stacks = [
        BarStack::new("bending", bending.clone()),
        BarStack::new("stretching", bending.iter().map(|b| 1.0 - b).collect()),
    ];
    let spec = PlotSpec::new("Strain-energy split", "eigenmode", "fraction of strain energy");
    bar_chart(&dir.join("e.png"), &spec, &modes, &stacks).unwrap();
    check_png(&dir.join("e.png"), (800, 600));
    bar_chart(&dir.join("e.svg"), &spec, &modes, &stacks).unwrap();
    check_svg(&dir.join("e.svg"), &["bending", "stretching", "mode 1", "mode 6"]);

    let mixed = [BarStack::new("up", vec![1.0, -2.0]), BarStack::new("", vec![0.0, 0.0])];
    let two = ["a".to_string(), "b".to_string()];
    bar_chart(&dir.join("mixed.svg"), &spec, &two, &mixed).unwrap();
    let zero = [BarStack::new("z", vec![0.0, 0.0])];
    bar_chart(&dir.join("zero.png"), &spec, &two, &zero).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bar_chart_bad_inputs_have_exact_messages() {
    let dir = scratch("badbars");
    let p = dir.join("b.png");
    let spec = PlotSpec::default();
    let cats = ["m1".to_string(), "m2".to_string()];
    let e = bar_chart(&p, &spec, &cats, &[BarStack::new("bending", vec![0.5])]).unwrap_err();
    assert_eq!(e.to_string(), "bar stack \"bending\": expected 2 entries, found 1");
    let e = bar_chart(&p, &spec, &[], &[]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "nothing to plot: bar_chart needs at least one category and one stack"
    );
    let e = bar_chart(&p, &spec, &cats, &[BarStack::new("a", vec![f64::NAN; 2])]).unwrap_err();
    assert_eq!(e.to_string(), "nothing to plot: no bar stack has a finite value");
    let log = PlotSpec { log_y: true, ..PlotSpec::default() };
    let e = bar_chart(&p, &log, &cats, &[BarStack::new("a", vec![1.0; 2])]).unwrap_err();
    assert_eq!(e.to_string(), "invalid input: bar_chart does not support log_y");
    assert!(!p.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn path_plot_writes_trajectories() {
    let dir = scratch("path");
    let arc: Vec<(f64, f64)> = (0..30)
        .map(|i| f64::from(i) * 0.05)
        .map(|t| (0.2 * t.sin(), 0.2 * (1.0 - t.cos())))
        .collect();
    let straight: Vec<(f64, f64)> = (0..30).map(|i| (f64::from(i) * 0.01, 0.0)).collect();
    let paths = [Series::new("turn left", arc), Series::new("straight", straight)];
    let spec = PlotSpec::new("Robot paths", "x (m)", "y (m)");
    path_plot(&dir.join("p.png"), &spec, &paths).unwrap();
    check_png(&dir.join("p.png"), (800, 600));
    path_plot(&dir.join("p.svg"), &spec, &paths).unwrap();
    check_svg(&dir.join("p.svg"), &["turn left", "straight", "x (m)", "y (m)"]);
    path_plot(&dir.join("one.svg"), &spec, &[Series::new("still", vec![(0.1, 0.1)])]).unwrap();

    let log = PlotSpec { log_y: true, ..spec };
    let e = path_plot(&dir.join("q.png"), &log, &paths).unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid input: path_plot draws equal scales on both axes and does not support log_y"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_extension_and_size_are_typed_errors() {
    let dir = scratch("ext");
    let s = two_series();
    let spec = PlotSpec::default();
    for name in ["plot.jpg", "plot", "plot.png.txt"] {
        let p = dir.join(name);
        let want =
            format!("unsupported file extension of `{}`: expected .png or .svg", p.display());
        assert_eq!(line_plot(&p, &spec, &s).unwrap_err().to_string(), want);
        assert_eq!(path_plot(&p, &spec, &s).unwrap_err().to_string(), want);
        let cats = ["a".to_string()];
        let e = bar_chart(&p, &spec, &cats, &[BarStack::new("a", vec![1.0])]).unwrap_err();
        assert_eq!(e.to_string(), want);
        assert!(!p.exists());
    }
    let tiny = PlotSpec { width: 10, height: 10, ..PlotSpec::default() };
    let e = line_plot(&dir.join("t.png"), &tiny, &s).unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid input: plot size 10x10 px is outside 200x150 to 8192x8192 px"
    );
    for name in ["t.png", "t.svg"] {
        let missing = dir.join("missing").join(name);
        let e = line_plot(&missing, &spec, &s).unwrap_err();
        crate::io::error::assert_not_found(&e, &missing);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn axis_ticks_and_labels() {
    let a = Axis::linear((0.0, 1.0));
    let labels: Vec<String> = a.ticks(8).iter().map(|&v| a.label(v)).collect();
    assert_eq!(labels, ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"].map(String::from));
    let a = Axis::linear((-2.1e-4, 3.3e-4));
    let labels: Vec<String> = a.ticks(8).iter().map(|&v| a.label(v)).collect();
    assert_eq!(labels, ["-2e-4", "-1e-4", "0", "1e-4", "2e-4", "3e-4"].map(String::from));
    let a = Axis::linear((1.2e6, 1.9e6));
    assert_eq!(a.label(1.5e6), "1.5e6");
    let a = Axis::log10(log_padded((0.02, 300.0)).unwrap());
    let labels: Vec<String> = a.ticks(8).iter().map(|&v| a.label(v)).collect();
    assert_eq!(labels, ["0.01", "0.1", "1", "10", "100", "1000"].map(String::from));
    let a = Axis::log10(log_padded((1e-30, 1e30)).unwrap());
    assert!(a.ticks(8).len() <= 8);
    let a = Axis::categories(20);
    assert_eq!(a.ticks(8), [0.0, 3.0, 6.0, 9.0, 12.0, 15.0, 18.0]);
}

#[test]
fn ranges_are_padded_and_equal_aspect_holds() {
    assert_eq!(padded((0.0, 10.0)).unwrap(), (-0.5, 10.5));
    assert_eq!(padded((3.0, 3.0)).unwrap(), (2.85, 3.15));
    assert_eq!(padded((0.0, 0.0)).unwrap(), (-1.0, 1.0));
    assert_eq!(log_padded((5.0, 5.0)).unwrap(), (1.0, 10.0));
    let e = padded((-f64::MAX, f64::MAX)).unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid input: data range -1.7976931348623157e308 to 1.7976931348623157e308 is too large to plot"
    );
    let (x, y) = equal_aspect((0.0, 1.0), (0.0, 0.1), (601, 401));
    let per_px = ((x.1 - x.0) / 600.0, (y.1 - y.0) / 400.0);
    assert!((per_px.0 - per_px.1).abs() < 1e-15, "{per_px:?}");
    assert_eq!(x, (0.0, 1.0));
    assert!((y.0 + y.1 - 0.1).abs() < 1e-15 && y.1 - y.0 > 0.1);
}

/// Writes one chart of each kind to `target/io-plot-gallery/` for looking at by eye:
/// `cargo test --release --lib io::plot::tests::gallery -- --ignored`.
#[test]
#[ignore = "writes charts to target/io-plot-gallery/ to look at by eye"]
fn gallery() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/io-plot-gallery");
    std::fs::create_dir_all(&dir).unwrap();
    let spec = PlotSpec::new("Step size under load", "load (N)", "step (m)");
    let mut s = two_series();
    s[0].points[5].1 = f64::NAN;
    for ext in ["png", "svg"] {
        line_plot(&dir.join(format!("line.{ext}")), &spec, &s).unwrap();
        let decay: Vec<(f64, f64)> =
            (0..40).map(|i| (f64::from(i), 10f64.powf(-0.2 * f64::from(i)))).collect();
        let log = PlotSpec { log_y: true, ..PlotSpec::new("Residual", "iteration", "|r| (N)") };
        line_plot(&dir.join(format!("log.{ext}")), &log, &[Series::new("Newton", decay)]).unwrap();
        let modes: Vec<String> = (1..=8).map(|i| format!("mode {i}")).collect();
        let b: Vec<f64> = (0..8).map(|i| 1.0 - f64::from(i) / 8.0).collect();
        let stacks = [
            BarStack::new("bending", b.clone()),
            BarStack::new("stretching", b.iter().map(|v| 1.0 - v).collect()),
        ];
        let bspec = PlotSpec::new("Strain-energy split", "eigenmode", "fraction");
        bar_chart(&dir.join(format!("bars.{ext}")), &bspec, &modes, &stacks).unwrap();
        let arc: Vec<(f64, f64)> = (0..30)
            .map(|i| f64::from(i) * 0.05)
            .map(|t| (0.2 * t.sin(), 0.2 * (1.0 - t.cos())))
            .collect();
        let straight: Vec<(f64, f64)> = (0..30).map(|i| (f64::from(i) * 0.01, 0.0)).collect();
        let pspec = PlotSpec::new("Robot paths", "x (m)", "y (m)");
        path_plot(
            &dir.join(format!("path.{ext}")),
            &pspec,
            &[Series::new("turn left", arc), Series::new("straight", straight)],
        )
        .unwrap();
        for name in ["line", "log", "bars", "path"] {
            let len = std::fs::metadata(dir.join(format!("{name}.{ext}"))).unwrap().len();
            assert!(len > 1000, "{name}.{ext}: {len} bytes");
        }
    }
}

#[test]
fn smallest_size_with_long_names_does_not_panic() {
    let dir = scratch("small");
    let long = "a very long legend entry that is much wider than the whole figure itself";
    let spec = PlotSpec { width: 200, height: 150, ..PlotSpec::new(long, long, long) };
    let s = [Series::new(long, vec![(0.0, 1.0), (1.0, 2.0)])];
    let cats = [long.to_string(), "b".into()];
    let stacks = [BarStack::new(long, vec![1.0, 2.0])];
    for ext in ["png", "svg"] {
        line_plot(&dir.join(format!("l.{ext}")), &spec, &s).unwrap();
        path_plot(&dir.join(format!("p.{ext}")), &spec, &s).unwrap();
        bar_chart(&dir.join(format!("b.{ext}")), &spec, &cats, &stacks).unwrap();
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn legend_goes_to_the_emptiest_corner() {
    use plotters::chart::SeriesLabelPosition as P;
    let corner =
        |pts: &[(f64, f64)]| canvas::best_corner(pts.iter().copied(), (100, 50), (600, 400));
    assert_eq!(corner(&[]), P::UpperRight);
    assert_eq!(corner(&[(0.95, 0.95)]), P::UpperLeft);
    assert_eq!(corner(&[(0.95, 0.95), (0.05, 0.95)]), P::LowerRight);
    assert_eq!(corner(&[(0.95, 0.95), (0.05, 0.95), (0.9, 0.1), (0.9, 0.05)]), P::LowerLeft);
}
