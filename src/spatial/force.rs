use nalgebra::{Vector3, Vector6};

/// A spatial force vector (wrench): force `f`, and moment `n` about the
/// origin of the frame it is expressed in.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    /// Linear force \[N\].
    pub f: Vector3<f64>,
    /// Moment about the frame origin [N·m].
    pub n: Vector3<f64>,
}

impl Force {
    /// The zero wrench.
    #[inline]
    pub fn zero() -> Self {
        Self { f: Vector3::zeros(), n: Vector3::zeros() }
    }

    /// From its linear and angular parts.
    #[inline]
    pub fn new(f: Vector3<f64>, n: Vector3<f64>) -> Self {
        Self { f, n }
    }

    /// As a 6-vector [linear; angular].
    #[inline]
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.f.x, self.f.y, self.f.z, self.n.x, self.n.y, self.n.z)
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    #[inline]
    fn add(self, o: Force) -> Force {
        Force { f: self.f + o.f, n: self.n + o.n }
    }
}

impl std::ops::AddAssign for Force {
    #[inline]
    fn add_assign(&mut self, o: Force) {
        self.f += o.f;
        self.n += o.n;
    }
}

impl std::ops::Sub for Force {
    type Output = Force;
    #[inline]
    fn sub(self, o: Force) -> Force {
        Force { f: self.f - o.f, n: self.n - o.n }
    }
}

impl std::ops::Mul<f64> for Force {
    type Output = Force;
    #[inline]
    fn mul(self, s: f64) -> Force {
        Force { f: self.f * s, n: self.n * s }
    }
}
