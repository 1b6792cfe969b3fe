//! The reference paths: shapes, timing and argument checks.

use baornn_core::prelude::*;
use nalgebra::Vector3;

fn path_length(t: &impl Trajectory, period: f64) -> f64 {
    let n = 200_000;
    (0..n)
        .map(|i| {
            let a = t.position(period * i as f64 / n as f64);
            let b = t.position(period * (i + 1) as f64 / n as f64);
            (b - a).norm()
        })
        .sum()
}

#[test]
fn circle_has_its_radius_period_and_plane() {
    let c = Circle::paper();
    for i in 0..100 {
        let t = i as f64 * 0.37;
        let p = c.position(t);
        assert!(((p - c.center).norm() - 0.5).abs() < 1e-12);
        assert!((p.z - 1.0).abs() < 1e-12, "horizontal");
        assert!((c.position(t + 20.0) - p).norm() < 1e-12, "periodic");
    }
    assert!((c.position(0.0) - Vector3::new(1.5, 0.0, 1.0)).norm() < 1e-12);
    assert!((c.position(5.0) - Vector3::new(1.0, 0.5, 1.0)).norm() < 1e-12);
    assert!((path_length(&c, 20.0) - std::f64::consts::PI).abs() < 1e-6);
    // A tilted plane: non-orthogonal (a, b) are orthonormalised.
    let t = Circle::new(
        Vector3::zeros(),
        1.0,
        4.0,
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(1.0, 0.0, 1.0),
    )
    .unwrap();
    assert!((t.position(1.0) - Vector3::new(0.0, 0.0, 1.0)).norm() < 1e-12);
}

#[test]
fn rectangle_is_at_its_corners_at_corner_times() {
    let r = Rectangle::paper();
    for (i, &t) in r.corner_times.iter().enumerate() {
        assert!((r.position(t) - r.corners[i]).norm() < 1e-12);
        assert!((r.position(t + 20.0) - r.corners[i]).norm() < 1e-12);
    }
    assert!((r.position(2.5) - Vector3::new(1.0, -0.4, 1.0)).norm() < 1e-12);
    assert!((r.position(20.0) - r.corners[0]).norm() < 1e-12);
    assert!((r.position(-5.0) - r.corners[3]).norm() < 1e-12);
    assert!((path_length(&r, 20.0) - 3.2).abs() < 1e-9);
}

#[test]
fn rhodonea_paper_preset_is_the_papers_formula() {
    let r = Rhodonea::paper();
    let d = Vector3::new(1.0, 0.0, 1.0);
    let sigma = 0.1;
    let mut max_r: f64 = 0.0;
    let n = 20_000;
    for i in 0..=n {
        let t = 20.0 * i as f64 / n as f64;
        // x_r(t) − D = σ cos(2t) (cos t, 0, sin t), with the angle t in radians.
        let expected = d + Vector3::new(t.cos(), 0.0, t.sin()) * sigma * (2.0 * t).cos();
        let p = r.position(t);
        assert!(
            (p - expected).norm() < 1e-12,
            "t = {t}: {p:?} vs {expected:?}"
        );
        max_r = max_r.max((p - d).norm());
    }
    assert!((max_r - sigma).abs() < 1e-6);
    // About 3.1 m of path in 20 s, like the circle and the rectangle.
    let len = path_length(&r, 20.0);
    assert!((len - 3.1).abs() < 0.05, "length {len}");
    // With a period the angle is 2πt/T: a whole four-petal rose in T seconds.
    let timed = Rhodonea::new(d, 0.3, 2.0, Some(20.0), Vector3::x(), Vector3::y()).unwrap();
    let mut through_centre = 0;
    for i in 0..4000 {
        let p = timed.position(20.0 * i as f64 / 4000.0);
        assert!((p.z - 1.0).abs() < 1e-12);
        if (p - d).norm() < 1e-9 {
            through_centre += 1;
        }
    }
    // cos(2φ) = 0 four times a lap, at t = 2.5, 7.5, 12.5, 17.5 s.
    assert_eq!(through_centre, 4);
}

#[test]
fn piecewise_linear_interpolates_and_holds_the_ends() {
    let t = [0.0, 1.0, 3.0];
    let xyz = [[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [1.0, 0.0, 3.0]];
    let p = PiecewiseLinear::new(&t, &xyz).unwrap();
    assert_eq!(p.position(-1.0), Vector3::zeros());
    assert_eq!(p.position(0.5), Vector3::new(0.5, 1.0, 1.5));
    assert_eq!(p.position(1.0), Vector3::new(1.0, 2.0, 3.0));
    assert_eq!(p.position(2.0), Vector3::new(1.0, 1.0, 3.0));
    assert_eq!(p.position(9.0), Vector3::new(1.0, 0.0, 3.0));
}

#[test]
fn bad_trajectory_arguments_are_named() {
    let e = |name| CoreError::InvalidParameter { name };
    let c = Vector3::new(1.0, 0.0, 1.0);
    assert_eq!(
        Circle::new(c, -1.0, 20.0, Vector3::x(), Vector3::y()),
        Err(e("radius"))
    );
    assert_eq!(
        Circle::new(c, 1.0, 0.0, Vector3::x(), Vector3::y()),
        Err(e("period"))
    );
    assert_eq!(
        Circle::new(c, 1.0, 1.0, Vector3::x(), Vector3::x() * 2.0),
        Err(e("b"))
    );
    assert_eq!(
        Circle::new(
            Vector3::new(f64::NAN, 0.0, 0.0),
            1.0,
            1.0,
            Vector3::x(),
            Vector3::y()
        ),
        Err(e("center"))
    );
    let corners = Rectangle::paper().corners;
    assert_eq!(
        Rectangle::new(corners, [0.0, 5.0, 5.0, 15.0], 20.0),
        Err(e("corner_times"))
    );
    assert_eq!(
        Rectangle::new(corners, [0.0, 5.0, 10.0, 15.0], 15.0),
        Err(e("period"))
    );
    assert_eq!(
        Rhodonea::new(c, 0.0, 2.0, None, Vector3::x(), Vector3::y()),
        Err(e("sigma"))
    );
    assert_eq!(
        PiecewiseLinear::new(&[0.0, 0.0], &[[0.0; 3]; 2]),
        Err(e("t"))
    );
    assert_eq!(PiecewiseLinear::new(&[0.0], &[[0.0; 3]; 2]), Err(e("xyz")));
    assert_eq!(PiecewiseLinear::new(&[], &[]), Err(e("xyz")));
    assert_eq!(
        PiecewiseLinear::new(&[0.0], &[[f64::INFINITY, 0.0, 0.0]]),
        Err(e("xyz"))
    );
}
