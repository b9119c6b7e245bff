//! Why a reconstruction was refused.

/// Bad input to the ball-pivoting reconstruction. Checked before any work is done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BallPivotError {
    /// No points were given.
    #[error("the point cloud is empty")]
    EmptyCloud,
    /// Points and normals differ in number.
    #[error("{points} points but {normals} normals")]
    LengthMismatch {
        /// Number of points.
        points: usize,
        /// Number of normals.
        normals: usize,
    },
    /// Too many points for 32-bit indices.
    #[error("{0} points exceed the 2^32 - 1 supported")]
    TooManyPoints(usize),
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a non-finite coordinate {value:?}")]
    NonFinitePoint {
        /// Index of the point.
        index: usize,
        /// The offending coordinates.
        value: [f64; 3],
    },
    /// A normal is zero, NaN or infinite (normals must give the outward side).
    #[error("normal {index} is zero or not finite ({value:?}); every point needs an outward normal")]
    BadNormal {
        /// Index of the point.
        index: usize,
        /// The offending normal.
        value: [f64; 3],
    },
    /// The radius list is empty.
    #[error("radii: give at least one ball radius")]
    NoRadii,
    /// A radius is zero, negative or not finite.
    #[error("radii[{index}] = {value}: ball radii must be finite and > 0")]
    NonPositiveRadius {
        /// Position in the list.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The radii are not strictly increasing.
    #[error("radii[{index}] = {value} is not larger than radii[{}] = {previous}: radii must be strictly increasing", .index - 1)]
    UnsortedRadii {
        /// Position in the list.
        index: usize,
        /// The value.
        value: f64,
        /// The preceding value.
        previous: f64,
    },
    /// Another parameter is out of range.
    #[error("{name}: {message}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// What is wrong.
        message: String,
    },
}
