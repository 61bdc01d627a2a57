//! The one error type of the crate: everything that can be wrong with input is
//! reported when a value is made, never while drawing.

use core::fmt;

/// What is wrong with an input, as found when a mesh, target, texture or
/// material is made.
///
/// ```
/// use fixel::{Error, Mesh};
/// let err = Mesh::new(&[[0.0, 0.0, 0.0]], &[[0, 1, 2]]).unwrap_err();
/// assert_eq!(err, Error::IndexOutOfRange { triangle: 0, index: 1, vertices: 1 });
/// assert_eq!(err.to_string(), "triangle 0 names vertex 1 but the mesh has 1 vertices");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// A triangle names a vertex past the end of the vertex table.
    IndexOutOfRange {
        /// Position of the triangle in the index table.
        triangle: usize,
        /// The offending index.
        index: u16,
        /// Length of the vertex table.
        vertices: usize,
    },
    /// A per-vertex table (uv, colour) does not have one entry per vertex.
    TableLength {
        /// Which table: `"uv"`, `"color"`.
        table: &'static str,
        /// Its length.
        len: usize,
        /// The number of vertices.
        vertices: usize,
    },
    /// The vertex table has more entries than `u16` indices can name.
    TooManyVertices(usize),
    /// A vertex position or attribute is NaN or infinite.
    NonFinite {
        /// Which table: `"position"`, `"uv"`.
        table: &'static str,
        /// Index of the vertex.
        vertex: usize,
    },
    /// A builder ran out of its const-generic capacity.
    Capacity {
        /// What was being built.
        what: &'static str,
        /// How many entries it needed.
        needed: usize,
        /// Its capacity.
        capacity: usize,
    },
    /// Width or height is zero.
    ZeroSize,
    /// Width or height past what fixel supports.
    TooLarge {
        /// The largest supported width and height.
        max: usize,
    },
    /// The row stride is smaller than the width.
    StrideTooSmall {
        /// The stride given.
        stride: usize,
        /// The width given.
        width: usize,
    },
    /// A caller's slice is shorter than the layout it is said to hold.
    SliceTooShort {
        /// Its length.
        len: usize,
        /// The length needed.
        needed: usize,
    },
    /// A band of rows that does not lie inside the screen.
    BandOutsideScreen {
        /// First row of the band.
        y0: usize,
        /// Rows in the band.
        rows: usize,
        /// Screen height.
        height: usize,
    },
    /// A numeric parameter outside its valid range (e.g. a camera's near plane).
    BadParameter(&'static str),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::IndexOutOfRange {
                triangle,
                index,
                vertices,
            } => write!(
                f,
                "triangle {triangle} names vertex {index} but the mesh has {vertices} vertices"
            ),
            Error::TableLength {
                table,
                len,
                vertices,
            } => write!(
                f,
                "the {table} table has {len} entries but the mesh has {vertices} vertices"
            ),
            Error::TooManyVertices(n) => {
                write!(f, "{n} vertices is more than u16 indices can name (65536)")
            }
            Error::NonFinite { table, vertex } => {
                write!(f, "vertex {vertex} has a NaN or infinite {table}")
            }
            Error::Capacity {
                what,
                needed,
                capacity,
            } => write!(
                f,
                "{what} needs {needed} entries but the builder holds {capacity}"
            ),
            Error::ZeroSize => write!(f, "width and height must be at least 1"),
            Error::TooLarge { max } => write!(f, "width and height must be at most {max}"),
            Error::StrideTooSmall { stride, width } => {
                write!(f, "stride {stride} is smaller than width {width}")
            }
            Error::SliceTooShort { len, needed } => {
                write!(f, "slice holds {len} elements but {needed} are needed")
            }
            Error::BandOutsideScreen { y0, rows, height } => write!(
                f,
                "band of {rows} rows from row {y0} does not fit a screen {height} rows high"
            ),
            Error::BadParameter(what) => write!(f, "bad parameter: {what}"),
        }
    }
}

impl core::error::Error for Error {}
