//! `aeroarm.Multibody`: the multirotor family's rigid-body model (`aeroarm_core::multibody`) read
//! from a URDF (`aeroarm_sim::urdf`), exposed in Pinocchio's free-flyer conventions so that the
//! Python tests compare it with Pinocchio number for number (docs/multirotor.md, "The rigid-body
//! model"):
//!
//! - configuration `q = [x, y, z, qx, qy, qz, qw, q_1 .. q_n]` (`nq = 7 + n`): the base
//!   position (root link frame origin, inertial), the attitude quaternion (body to inertial,
//!   Pinocchio's xyzw order; normalized here), the joint positions in URDF order. A
//!   `continuous` joint is its angle here; Pinocchio stores `[cos, sin]` for it.
//! - velocity `v = [v_b, omega, qd]` (`nv = 6 + n`): the base twist in base coordinates
//!   (`v_b = R^T p_dot`), then the joint rates; accelerations are its time derivative.
//! - generalized forces in the same rows: base wrench `[force, torque]` in base coordinates, then
//!   the joint efforts.

use aeroarm_core::multibody::{DofVector, JointVector, Loads, Multibody, State, Transform};
use aeroarm_core::nalgebra::{Quaternion, UnitQuaternion, Vector3};
use aeroarm_sim::urdf::{load, UrdfModel};
use numpy::{ndarray::Array2, IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A floating-base rigid-body tree read from a URDF (Pinocchio's free-flyer conventions).
#[pyclass(name = "Multibody", module = "aeroarm._native")]
pub struct PyMultibody {
    model: UrdfModel,
}

fn vector(what: &str, x: &[f64], n: usize) -> PyResult<()> {
    if x.len() != n {
        return Err(PyValueError::new_err(format!("{what}: expected {n} numbers, got {}", x.len())));
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!("{what}[{i}] = {} is not finite", x[i])));
    }
    Ok(())
}

impl PyMultibody {
    fn mb(&self) -> &Multibody {
        &self.model.multibody
    }

    fn state(&self, q: &[f64], v: Option<&[f64]>) -> PyResult<State> {
        let n = self.mb().joints();
        vector("q", q, 7 + n)?;
        let quat = Quaternion::new(q[6], q[3], q[4], q[5]);
        if quat.norm() == 0.0 {
            return Err(PyValueError::new_err("q[3..7]: the quaternion is zero"));
        }
        let r = UnitQuaternion::from_quaternion(quat).to_rotation_matrix().into_inner();
        let mut s =
            State { base: Transform { rotation: r, translation: Vector3::new(q[0], q[1], q[2]) }, ..State::default() };
        for j in 0..n {
            s.q[j] = q[7 + j];
        }
        if let Some(v) = v {
            vector("v", v, 6 + n)?;
            for (i, x) in v.iter().enumerate() {
                s.v[i] = *x;
            }
        }
        Ok(s)
    }

    fn dof(&self, what: &str, x: &[f64]) -> PyResult<DofVector> {
        let nv = self.mb().dofs();
        vector(what, x, nv)?;
        let mut out = DofVector::zeros();
        out.as_mut_slice()[..nv].copy_from_slice(x);
        Ok(out)
    }

    fn out<'py>(&self, py: Python<'py>, x: &DofVector) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &x.as_slice()[..self.mb().dofs()])
    }
}

#[pymethods]
impl PyMultibody {
    /// Reads a URDF file; a bad file raises ValueError naming the element and its line.
    #[staticmethod]
    fn from_urdf(path: std::path::PathBuf) -> PyResult<Self> {
        let model = load(&path).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Self { model })
    }

    /// Number of configuration entries, 7 + n.
    #[getter]
    fn nq(&self) -> usize {
        7 + self.mb().joints()
    }

    /// Number of generalized velocities, 6 + n.
    #[getter]
    fn nv(&self) -> usize {
        self.mb().dofs()
    }

    /// The actuated joints' names, URDF order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names.clone()
    }

    /// Every link's name, URDF order.
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.model.link_names.clone()
    }

    /// Total mass [kg].
    #[getter]
    fn total_mass(&self) -> f64 {
        self.mb().total_mass()
    }

    /// Gravity in the inertial frame [m/s^2] (default [0, 0, -9.81]).
    #[getter]
    fn get_gravity(&self) -> [f64; 3] {
        self.mb().gravity.into()
    }

    #[setter]
    fn set_gravity(&mut self, g: [f64; 3]) -> PyResult<()> {
        vector("gravity", &g, 3)?;
        self.model.multibody.gravity = Vector3::from(g);
        Ok(())
    }

    /// The joints' damping coefficients (URDF <dynamics damping>), URDF order.
    #[getter]
    fn get_damping(&self) -> Vec<f64> {
        self.mb().damping().as_slice()[..self.mb().joints()].to_vec()
    }

    #[setter]
    fn set_damping(&mut self, d: Vec<f64>) -> PyResult<()> {
        let n = self.mb().joints();
        vector("damping", &d, n)?;
        if d.iter().any(|x| *x < 0.0) {
            return Err(PyValueError::new_err("damping: every entry must be >= 0"));
        }
        let mut v = JointVector::zeros();
        v.as_mut_slice()[..n].copy_from_slice(&d);
        self.model.multibody.set_damping(&v);
        Ok(())
    }

    /// The mass matrix M(q) (nv x nv), composite-rigid-body algorithm.
    fn mass_matrix<'py>(&self, py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = self.state(&q, None)?;
        let m = self.mb().crba(&s);
        let nv = self.mb().dofs();
        Ok(Array2::from_shape_fn((nv, nv), |(i, j)| m[(i, j)]).into_pyarray(py))
    }

    /// Inverse dynamics tau = M(q) a + h(q, v) (recursive Newton-Euler; no damping, as Pinocchio).
    fn rnea<'py>(&self, py: Python<'py>, q: Vec<f64>, v: Vec<f64>, a: Vec<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = self.state(&q, Some(&v))?;
        let a = self.dof("a", &a)?;
        Ok(self.out(py, &self.mb().rnea(&s, &a, &Loads::zero())))
    }

    /// Forward dynamics a = M^-1 (tau - h) (articulated-body algorithm; no damping, as Pinocchio).
    fn aba<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
        v: Vec<f64>,
        tau: Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = self.state(&q, Some(&v))?;
        let tau = self.dof("tau", &tau)?;
        Ok(self.out(py, &self.mb().aba(&s, &tau, &Loads::zero())))
    }

    /// Forward dynamics with the joint damping: ABA with the efforts (n numbers) minus
    /// damping * qd, no base wrench.
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
        v: Vec<f64>,
        efforts: Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = self.state(&q, Some(&v))?;
        let n = self.mb().joints();
        vector("efforts", &efforts, n)?;
        let mut e = JointVector::zeros();
        e.as_mut_slice()[..n].copy_from_slice(&efforts);
        Ok(self.out(py, &self.mb().forward_dynamics(&s, &e, &Loads::zero())))
    }

    /// (kinetic, potential) energy [J].
    fn energy(&self, q: Vec<f64>, v: Vec<f64>) -> PyResult<(f64, f64)> {
        let s = self.state(&q, Some(&v))?;
        let e = self.mb().energy(&s);
        Ok((e.kinetic, e.potential))
    }

    /// A link point's inertial position [m] (`offset` in the link frame).
    #[pyo3(signature = (link, q, offset = [0.0, 0.0, 0.0]))]
    fn point_position(&self, link: &str, q: Vec<f64>, offset: [f64; 3]) -> PyResult<[f64; 3]> {
        let s = self.state(&q, None)?;
        let f = self.model.frame(link).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let kin = self.mb().kinematics(&s);
        Ok(self.mb().point_position(&kin, &f, &Vector3::from(offset)).into())
    }
}
