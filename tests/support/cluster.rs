//! The four-marker cluster of the docs' examples (mm): the origin, one marker on each of the
//! x and y axes and one above the plane they span, so no three are collinear.

use nalgebra::Vector3;

/// The cluster's markers in its own frame.
pub fn marker_cluster() -> Vec<Vector3<f64>> {
    vec![
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(30.0, 0.0, 0.0),
        Vector3::new(0.0, 30.0, 0.0),
        Vector3::new(10.0, 10.0, 25.0),
    ]
}
