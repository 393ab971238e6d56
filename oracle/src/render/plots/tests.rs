use super::*;

#[test]
fn a_long_line_keeps_its_envelope_and_a_track_its_shape() {
    let short: Vec<(f64, f64)> = (0..10).map(|k| (k as f64, 1.0)).collect();
    assert_eq!(decimated(short.clone(), 4), short, "short lines are kept whole");
    // 1000 points in 10 columns: at most 4 a column, the spike at 503 and both ends kept.
    let line: Vec<(f64, f64)> =
        (0..1000).map(|k| (k as f64, if k == 503 { 9.0 } else { (k % 7) as f64 })).collect();
    let kept = decimated(line.clone(), 10);
    assert!(
        kept.len() <= 40
            && kept.contains(&(503.0, 9.0))
            && kept[0] == line[0]
            && kept.last() == line.last(),
        "{}",
        kept.len()
    );
    assert!(kept.windows(2).all(|w| w[0].0 < w[1].0), "in order");
    let circle: Vec<(f64, f64)> =
        (0..1000).map(|k| ((k as f64 / 100.0).cos(), (k as f64 / 100.0).sin())).collect();
    let track = decimated(circle.clone(), 10);
    assert!(track.len() <= 21 && track[0] == circle[0] && track.last() == circle.last());
}

#[test]
fn arrowheads_point_the_way_the_line_goes() {
    let line = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)];
    let heads = arrowheads(&line, 2, 1.0);
    assert_eq!(heads.len(), 2);
    assert_eq!(heads[0][0], (5.0, 0.0), "the first at a quarter of the length, pointing east");
    assert!(heads[0][1].0 < 5.0 && heads[0][2].0 < 5.0, "its back behind the tip");
    assert_eq!(heads[1][0], (10.0, 5.0), "the second at three quarters, pointing north");
    assert!(heads[1][1].1 < 5.0);
    assert!(
        arrowheads(&[(1.0, 1.0)], 3, 1.0).is_empty()
            && arrowheads(&[(1.0, 1.0), (1.0, 1.0)], 3, 1.0).is_empty()
    );
    assert_eq!(wrap("a bb ccc dddd", 6), ["a bb", "ccc", "dddd"]);
}

#[test]
fn a_blown_up_line_draws_what_it_can_and_says_what_it_cannot() {
    // Each of these hung plotters (an axis padded or ticked to infinity) before the limit.
    let dir = tempfile::tempdir().unwrap();
    for big in [1e300, 5e307, f64::MAX] {
        for (log_y, equal_axes) in [(false, false), (true, false), (false, true)] {
            let points = vec![(0.0, 1.0), (1.0, big), (2.0, 2.0), (big, 3.0)];
            let series = vec![(Series { name: "run", points }, LineStyle::Solid)];
            let plot = Plot { log_y, equal_axes, ..Plot::new("t".into(), "x", "y", series) };
            assert_eq!(unplottable(&plot), 2);
            let path = dir.path().join("blown.svg");
            draw(&path, &plot).unwrap();
            let svg = std::fs::read_to_string(&path).unwrap();
            assert!(svg.contains("2 points beyond ±1e100"), "{big} {log_y} {equal_axes}");
        }
    }
}

#[test]
fn ticks_read_as_written() {
    for (v, text) in [
        (0.39999999999999994, "0.4"),
        (0.15000000000000002, "0.15"),
        (1500.0, "1500"),
        (0.0, "0"),
        (-0.0, "0"),
        (-2.5, "-2.5"),
        (1e-7, "0.0000001"),
        (123456.7, "123457"),
        (-1e-15, "0"),
        (999999999.0, "999999999"),
        (1.5e12, "1.5e12"),
        (-2e300, "-2e300"),
    ] {
        assert_eq!(tick_label(v), text, "{v:?}");
    }
}

#[test]
fn writes_an_svg_with_text_legend_and_markers() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.svg");
    let s = Series { name: "true", points: (0..10).map(|k| (k as f64, (k * k) as f64)).collect() };
    let t = Series {
        name: "lisp-new",
        points: (0..10).map(|k| (k as f64, (k * k) as f64 + 0.5)).collect(),
    };
    let plot = Plot {
        title: "Track".into(),
        x_label: "east (ft)",
        y_label: "north (ft)",
        series: vec![(s, LineStyle::Solid), (t, LineStyle::Dashed)],
        equal_axes: true,
        log_y: false,
        markers: vec![(1.0, 1.0)],
        markers_label: "GPS fix",
        spans: vec![],
        paired: false,
        start_and_direction: true,
        note: "lisp-new lies on true: at most 0.5 ft apart".into(),
    };
    draw(&path, &plot).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(
        svg.contains("<svg")
            && svg.contains("Track")
            && svg.contains("polyline")
            && svg.contains("lisp-new")
            && svg.contains("GPS fix")
    );
    assert!(
        svg.contains("start; arrows: direction")
            && svg.contains("lisp-new lies on true:")
            && svg.contains("0.5 ft apart")
            && svg.contains("<polygon")
    );
    let log = Plot { log_y: true, spans: vec![(2.0, 4.0)], markers: vec![], ..plot };
    draw(&path, &log).unwrap();
    assert!(std::fs::read_to_string(&path).unwrap().contains("periods of GPS fixes"));
}

#[test]
fn bands_and_boxes_draw_what_they_are_given() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("b.svg");
    let points = (0..5000).map(|k| (k as f64 / 10.0, 1.0, 2.0 + (k % 3) as f64, 9.0)).collect();
    band_plot(
        &path,
        "Error over seeds",
        "time (s)",
        "error (ft)",
        &[Band { name: "K = 0.1", points }],
        vec![(0.0, 11.0)],
    )
    .unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(
        svg.contains("Error over seeds")
            && svg.contains("K = 0.1")
            && svg.contains("polygon")
            && svg.contains("periods of GPS fixes")
    );
    assert!(svg.len() < 200_000, "5000 records decimated: {} bytes", svg.len());
    let values: Vec<f64> = (1..=100).map(f64::from).collect();
    box_plot(
        &path,
        "Before the first surfacing",
        "K1 = K2",
        "error (ft)",
        &[("0".into(), values.clone()), ("0.1".into(), values.iter().map(|v| v / 2.0).collect())],
    )
    .unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(
        svg.contains("Before the first surfacing")
            && svg.contains("\n0.1\n</text>")
            && svg.matches("<rect").count() == 5,
        "the background and two boxes, filled and outlined"
    );
}

#[test]
fn surfaced_spans_join_fixes_a_second_apart() {
    assert_eq!(
        surfaced_spans(&[0.0, 1.0, 2.0, 10.0, 11.0, 30.0]),
        vec![(0.0, 2.0), (10.0, 11.0), (30.0, 30.0)]
    );
    assert!(surfaced_spans(&[]).is_empty());
}

#[test]
fn a_flat_line_gets_an_axis_of_its_own_size() {
    for (value, expected) in [(0.0, (-0.05, 0.05)), (1500.0, (1425.0, 1575.0))] {
        let points = vec![(0.0, value), (1.0, value)];
        let plot =
            Plot::new("t".into(), "x", "y", vec![(Series { name: "a", points }, LineStyle::Solid)]);
        let (_, y) = bounds(&plot);
        approx::assert_relative_eq!(y.0, expected.0);
        approx::assert_relative_eq!(y.1, expected.1);
    }
}

#[test]
fn a_band_keeps_every_peak_of_its_edges() {
    // 10 000 records with one spike in the upper edge and one dip in the lower, at records
    // no stride would land on: both survive at 2 points a column of 500 columns.
    let points: Vec<(f64, f64, f64, f64)> = (0..10_000)
        .map(|k| {
            let t = k as f64 * 0.1;
            let low = if k == 4_321 { -5.0 } else { 1.0 };
            let high = if k == 7_777 { 50.0 } else { 3.0 };
            (t, low, 2.0, high)
        })
        .collect();
    let (low, high) = band_envelope(&points, 500);
    assert!(low.len() <= 2 * 1_000 && high.len() == low.len());
    assert_eq!(low.iter().map(|p| p.1).fold(f64::INFINITY, f64::min), -5.0);
    assert_eq!(high.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max), 50.0);
    assert_eq!((low[0].0, high.last().unwrap().0), (0.0, points[9_999].0), "the whole span");
}

#[test]
fn a_plot_that_cannot_be_written_names_its_file() {
    // A full disk (Linux's /dev/full): every kind of plot says which file it could not write.
    let full = Path::new("/dev/full");
    if !full.exists() {
        return;
    }
    let series = [Series { name: "a", points: vec![(0.0, 1.0), (1.0, 2.0)] }];
    let band = [Band { name: "b", points: vec![(0.0, 0.0, 1.0, 2.0), (1.0, 0.0, 1.0, 2.0)] }];
    let rows = [("run".to_string(), vec![1.0, 2.0])];
    let forest = [ForestRow { label: "r", median: 0.1, low: 0.0, high: 0.2, band: 0.5 }];
    let results = [
        line_plot(full, "t", "x", "y", &series, false),
        band_plot(full, "t", "x", "y", &band, vec![(0.2, 0.4)]),
        dot_plot(full, "t", "x", &rows, "legend"),
        box_plot(full, "t", "x", "y", &rows),
        forest_plot(full, "t", "x", &forest),
    ];
    for (k, r) in results.into_iter().enumerate() {
        let e = format!("{:#}", r.err().unwrap_or_else(|| panic!("plot {k}: /dev/full took it")));
        assert!(e.starts_with("cannot write the plot /dev/full: "), "plot {k}: {e}");
    }
}

/// A track plot has equal feet per pixel on both axes (its area is not square), so a square
/// track is drawn square; without `equal_axes` the same square is drawn as wide as the area.
#[test]
fn a_track_plot_draws_a_square_track_square() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("track.svg");
    let corners = [(0.0, 0.0), (100.0, 0.0), (100.0, 100.0), (0.0, 100.0), (0.0, 0.0)];
    let series = [Series { name: "track", points: corners.to_vec() }];
    let extent = |equal_axes| {
        line_plot(&path, "t", "east (ft)", "north (ft)", &series, equal_axes).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        // The track is the polyline with the most points (the axes' lines have two).
        let xy: Vec<(f64, f64)> = svg
            .split("<polyline")
            .skip(1)
            .map(|line| {
                let points = line.split("points=\"").nth(1).unwrap().split('"').next().unwrap();
                points
                    .split_whitespace()
                    .map(|p| {
                        let (x, y) = p.split_once(',').unwrap();
                        (x.parse().unwrap(), y.parse().unwrap())
                    })
                    .collect::<Vec<(f64, f64)>>()
            })
            .max_by_key(|points| points.len())
            .expect("the track's polyline");
        let span = |f: fn(&(f64, f64)) -> f64| {
            let v: Vec<f64> = xy.iter().map(f).collect();
            v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
        };
        (span(|p| p.0), span(|p| p.1))
    };
    let (width, height) = extent(true);
    assert!((width - height).abs() <= 2.0, "{width} × {height} px");
    let (width, height) = extent(false);
    assert!(width > 1.1 * height, "{width} × {height} px");
}
