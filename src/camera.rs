//! Camera and transforms, in OpenGL's conventions: right-handed view space
//! looking down -z, clip coordinates (x, y, z, h) with the visible volume
//! `-h <= x, y, z <= h`.
//!
//! This stage is per vertex and uses `f32`. Only `+ - * /` and the crate's own
//! [`fmath`](mod@crate::fmath) functions are used (never std's), so the same input gives the same bits on
//! every target.

use crate::fmath;

/// A 4x4 matrix of `f32`, column-major like OpenGL: `cols[c][r]` is row `r` of column `c`.
///
/// ```
/// use fixel::Mat4;
/// let m = Mat4::translate([1.0, 2.0, 3.0]).mul(&Mat4::scale([2.0, 2.0, 2.0]));
/// assert_eq!(m.transform([1.0, 1.0, 1.0]), [3.0, 4.0, 5.0, 1.0]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mat4 {
    /// The four columns.
    pub cols: [[f32; 4]; 4],
}

impl Mat4 {
    /// The identity.
    pub const IDENTITY: Mat4 = Mat4 {
        cols: [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
    };

    /// `self * rhs`: applies `rhs` first, then `self`.
    pub fn mul(&self, rhs: &Mat4) -> Mat4 {
        let mut out = [[0.0f32; 4]; 4];
        for (c, col) in out.iter_mut().enumerate() {
            for (r, v) in col.iter_mut().enumerate() {
                let mut s = 0.0;
                for k in 0..4 {
                    s += self.cols[k][r] * rhs.cols[c][k];
                }
                *v = s;
            }
        }
        Mat4 { cols: out }
    }

    /// The homogeneous image of the point `p` (with w = 1).
    pub fn transform(&self, p: [f32; 3]) -> [f32; 4] {
        let c = &self.cols;
        let mut out = [0.0f32; 4];
        for (r, v) in out.iter_mut().enumerate() {
            *v = c[0][r] * p[0] + c[1][r] * p[1] + c[2][r] * p[2] + c[3][r];
        }
        out
    }

    /// Translation by `t`.
    pub fn translate(t: [f32; 3]) -> Mat4 {
        let mut m = Mat4::IDENTITY;
        m.cols[3] = [t[0], t[1], t[2], 1.0];
        m
    }

    /// Scale by `s` along each axis.
    pub fn scale(s: [f32; 3]) -> Mat4 {
        let mut m = Mat4::IDENTITY;
        m.cols[0][0] = s[0];
        m.cols[1][1] = s[1];
        m.cols[2][2] = s[2];
        m
    }

    /// Rotation by `angle` radians about the y axis (right-handed).
    pub fn rotate_y(angle: f32) -> Mat4 {
        let (s, c) = fmath::sin_cos(angle);
        let mut m = Mat4::IDENTITY;
        m.cols[0] = [c, 0.0, -s, 0.0];
        m.cols[2] = [s, 0.0, c, 0.0];
        m
    }

    /// Rotation by `angle` radians about the z axis (right-handed: x turns
    /// towards y).
    ///
    /// ```
    /// use fixel::Mat4;
    /// let p = Mat4::rotate_z(core::f32::consts::FRAC_PI_2).transform([1.0, 0.0, 0.0]);
    /// assert!(p[0].abs() < 1e-6 && (p[1] - 1.0).abs() < 1e-6);
    /// ```
    pub fn rotate_z(angle: f32) -> Mat4 {
        let (s, c) = fmath::sin_cos(angle);
        let mut m = Mat4::IDENTITY;
        m.cols[0] = [c, s, 0.0, 0.0];
        m.cols[1] = [-s, c, 0.0, 0.0];
        m
    }

    /// Rotation by `angle` radians about the x axis (right-handed).
    pub fn rotate_x(angle: f32) -> Mat4 {
        let (s, c) = fmath::sin_cos(angle);
        let mut m = Mat4::IDENTITY;
        m.cols[1] = [0.0, c, s, 0.0];
        m.cols[2] = [0.0, -s, c, 0.0];
        m
    }

    /// gluLookAt: the view matrix of an eye at `eye` looking at `target`,
    /// with `up` pointing up. Fails if the eye is at the target, `up` is
    /// parallel to the view direction, an input is not finite, or the eye
    /// is so far out (near `f32::MAX`) that the matrix would not be.
    ///
    /// ```
    /// use fixel::Mat4;
    /// let v = Mat4::look_at([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]).unwrap();
    /// let p = v.transform([0.0, 0.0, 0.0]);
    /// assert!((p[2] + 5.0).abs() < 1e-3);
    /// ```
    pub fn look_at(eye: [f32; 3], target: [f32; 3], up: [f32; 3]) -> Result<Mat4, crate::Error> {
        let all = [eye, target, up];
        if all.iter().flatten().any(|v| !v.is_finite()) {
            return Err(crate::Error::BadParameter("look_at input is not finite"));
        }
        let f = normalize(sub(target, eye))
            .ok_or(crate::Error::BadParameter("look_at eye equals target"))?;
        let s = normalize(cross(f, up)).ok_or(crate::Error::BadParameter(
            "look_at up is parallel to the view direction",
        ))?;
        let u = cross(s, f);
        let m = Mat4 {
            cols: [
                [s[0], u[0], -f[0], 0.0],
                [s[1], u[1], -f[1], 0.0],
                [s[2], u[2], -f[2], 0.0],
                [-dot(s, eye), -dot(u, eye), dot(f, eye), 1.0],
            ],
        };
        if !m.cols.iter().flatten().all(|v| v.is_finite()) {
            return Err(crate::Error::BadParameter(
                "look_at eye too far out (the translation overflows f32)",
            ));
        }
        Ok(m)
    }

    /// gluPerspective: `fovy_deg` the vertical field of view in degrees,
    /// `aspect` width over height. Fails unless `0 < fovy < 180`,
    /// `aspect > 0` and `0 < near < far`, all finite, and unless the four
    /// entries of the matrix come out as normal (finite, non-zero, not
    /// subnormal) `f32`s: a `far` past `f32::MAX / 2`, or a field of view
    /// or aspect so small or large that `cot(fovy / 2) / aspect` overflows
    /// or vanishes, is an [`Error::BadParameter`](crate::Error::BadParameter)
    /// rather than a matrix that clips everything away.
    ///
    /// ```
    /// use fixel::Mat4;
    /// assert!(Mat4::perspective(60.0, 4.0 / 3.0, 0.5, 100.0).is_ok());
    /// assert!(Mat4::perspective(60.0, 4.0 / 3.0, 0.0, 100.0).is_err());
    /// assert!(Mat4::perspective(60.0, 4.0 / 3.0, 0.5, f32::MAX).is_err()); // far + near overflows
    /// assert!(Mat4::perspective(1e-38, 1.0, 0.5, 100.0).is_err()); // cot(fovy / 2) overflows
    /// assert!(Mat4::perspective(60.0, 1e-39, 0.5, 100.0).is_err()); // f / aspect overflows
    /// ```
    pub fn perspective(
        fovy_deg: f32,
        aspect: f32,
        near: f32,
        far: f32,
    ) -> Result<Mat4, crate::Error> {
        let finite = [fovy_deg, aspect, near, far].iter().all(|v| v.is_finite());
        if !(finite && fovy_deg > 0.0 && fovy_deg < 180.0) {
            return Err(crate::Error::BadParameter(
                "fovy must be in (0, 180) degrees",
            ));
        }
        if aspect.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
            return Err(crate::Error::BadParameter("aspect must be positive"));
        }
        if !(near > 0.0 && far > near) {
            return Err(crate::Error::BadParameter("need 0 < near < far"));
        }
        let half = fovy_deg * (core::f32::consts::PI / 360.0);
        let (s, c) = fmath::sin_cos(half);
        let f = c / s;
        let mut m = Mat4 {
            cols: [[0.0; 4]; 4],
        };
        m.cols[0][0] = f / aspect;
        m.cols[1][1] = f;
        m.cols[2][2] = (far + near) / (near - far);
        m.cols[2][3] = -1.0;
        m.cols[3][2] = 2.0 * far * near / (near - far);
        let entries = [m.cols[0][0], m.cols[1][1], m.cols[2][2], m.cols[3][2]];
        if !entries.iter().all(|v| v.is_normal()) {
            return Err(crate::Error::BadParameter(
                "perspective out of f32 range (fovy, aspect or far too extreme)",
            ));
        }
        Ok(m)
    }
}

/// `a * b` is [`Mat4::mul`]: `b` applies first.
///
/// ```
/// use fixel::Mat4;
/// let m = Mat4::translate([1.0, 0.0, 0.0]) * Mat4::scale([2.0, 2.0, 2.0]);
/// assert_eq!(m, Mat4::translate([1.0, 0.0, 0.0]).mul(&Mat4::scale([2.0, 2.0, 2.0])));
/// ```
impl core::ops::Mul for Mat4 {
    type Output = Mat4;
    fn mul(self, rhs: Mat4) -> Mat4 {
        Mat4::mul(&self, &rhs)
    }
}

/// gluPerspective's four numbers, named: a camera's lens.
///
/// ```
/// use fixel::{Camera, Perspective};
/// let lens = Perspective { fovy_deg: 60.0, aspect: 320.0 / 240.0, near: 0.5, far: 100.0 };
/// let cam = Camera::new([0.0, 2.0, 6.0], [0.0, 0.5, 0.0], [0.0, 1.0, 0.0], lens).unwrap();
/// assert_eq!(cam, Camera::look_at_perspective([0.0, 2.0, 6.0], [0.0, 0.5, 0.0], [0.0, 1.0, 0.0], 60.0, 320.0 / 240.0, 0.5, 100.0).unwrap());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Perspective {
    /// Vertical field of view in degrees, in `(0, 180)`.
    pub fovy_deg: f32,
    /// Width over height.
    pub aspect: f32,
    /// Distance to the near plane, `> 0`.
    pub near: f32,
    /// Distance to the far plane, `> near`.
    pub far: f32,
}

/// A camera: a view matrix and a projection matrix.
///
/// ```
/// use fixel::Camera;
/// let cam = Camera::look_at_perspective(
///     [0.0, 2.0, 6.0], [0.0, 0.5, 0.0], [0.0, 1.0, 0.0], 60.0, 320.0 / 240.0, 0.5, 100.0,
/// ).unwrap();
/// let clip = cam.view_projection().transform([0.0, 0.5, 0.0]);
/// assert!(clip[0].abs() < 1e-4 && clip[1].abs() < 1e-4 && clip[3] > 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// World to view space.
    pub view: Mat4,
    /// View space to clip space.
    pub projection: Mat4,
}

impl Camera {
    /// gluLookAt followed by gluPerspective with `lens`: fails as
    /// [`Mat4::look_at`] and [`Mat4::perspective`] do.
    pub fn new(
        eye: [f32; 3],
        target: [f32; 3],
        up: [f32; 3],
        lens: Perspective,
    ) -> Result<Camera, crate::Error> {
        Ok(Camera {
            view: Mat4::look_at(eye, target, up)?,
            projection: Mat4::perspective(lens.fovy_deg, lens.aspect, lens.near, lens.far)?,
        })
    }

    /// gluLookAt followed by gluPerspective ([`Camera::new`] with the
    /// lens's four numbers in a row).
    #[allow(clippy::too_many_arguments)]
    pub fn look_at_perspective(
        eye: [f32; 3],
        target: [f32; 3],
        up: [f32; 3],
        fovy_deg: f32,
        aspect: f32,
        near: f32,
        far: f32,
    ) -> Result<Camera, crate::Error> {
        let lens = Perspective {
            fovy_deg,
            aspect,
            near,
            far,
        };
        Camera::new(eye, target, up, lens)
    }

    /// `projection * view`.
    pub fn view_projection(&self) -> Mat4 {
        self.projection.mul(&self.view)
    }
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalize(a: [f32; 3]) -> Option<[f32; 3]> {
    let len2 = dot(a, a);
    if !(len2 > 1e-30) || !len2.is_finite() {
        return None;
    }
    let inv = 1.0 / fmath::sqrt(len2);
    Some([a[0] * inv, a[1] * inv, a[2] * inv])
}
