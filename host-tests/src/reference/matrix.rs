//! A 4x4 matrix of `f64`, column-major like [`fixel::Mat4`].

/// A 4x4 `f64` matrix, column-major: `cols[c][r]` is row `r` of column `c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct M4 {
    /// The four columns.
    pub cols: [[f64; 4]; 4],
}

impl M4 {
    /// The identity.
    pub const IDENTITY: M4 = M4 {
        cols: [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
    };

    /// `self * rhs` (applies `rhs` first), in `f64`.
    pub fn mul(&self, rhs: &M4) -> M4 {
        let mut out = [[0.0f64; 4]; 4];
        for (c, col) in out.iter_mut().enumerate() {
            for (r, v) in col.iter_mut().enumerate() {
                *v = (0..4).map(|k| self.cols[k][r] * rhs.cols[c][k]).sum();
            }
        }
        M4 { cols: out }
    }

    /// The homogeneous image of the point `p` (with w = 1).
    pub fn transform(&self, p: [f64; 3]) -> [f64; 4] {
        let c = &self.cols;
        let mut out = [0.0f64; 4];
        for (r, v) in out.iter_mut().enumerate() {
            *v = c[0][r] * p[0] + c[1][r] * p[1] + c[2][r] * p[2] + c[3][r];
        }
        out
    }

    /// `projection * view` of a [`fixel::Camera`], multiplied in `f64` from the
    /// camera's (`f32`) matrices.
    pub fn from_camera(camera: &fixel::Camera) -> M4 {
        M4::from(&camera.projection).mul(&M4::from(&camera.view))
    }
}

impl From<&fixel::Mat4> for M4 {
    /// Widens every entry to `f64` (exactly).
    fn from(m: &fixel::Mat4) -> M4 {
        M4 {
            cols: m.cols.map(|c| c.map(f64::from)),
        }
    }
}

impl From<fixel::Mat4> for M4 {
    fn from(m: fixel::Mat4) -> M4 {
        M4::from(&m)
    }
}
