//! Mean thrust and input power of a rigid 2-D section in small harmonic
//! heave and pitch: Garrick (1936), NACA Report 567, on Theodorsen's (1935)
//! unsteady thin-airfoil loads.
//!
//! Conventions are Theodorsen's: semichord b, pivot at x = a*b from
//! mid-chord (a in semichords, positive aft), heave h positive DOWN, pitch
//! alpha positive nose UP, lift L up, moment M about the pivot nose up.
//! With Q = h' + U*alpha + b*(1/2 - a)*alpha' (downwash at 3/4 chord):
//!
//!   L = pi*rho*b^2*(h'' + U*alpha' - b*a*alpha'') + 2*pi*rho*U*b*C(k)*Q,
//!   M = pi*rho*b^2*(b*a*h'' - U*b*(1/2 - a)*alpha' - b^2*(1/8 + a^2)*alpha'')
//!       + 2*pi*rho*U*b^2*(a + 1/2)*C(k)*Q,
//!
//! Garrick's leading-edge suction S = (pi*rho*b/2)*(2*C(k)*Q - b*alpha')^2,
//! thrust T = S - L*alpha, input power P = L*h' - M*alpha'. For a motion
//! x(t) = Re[X e^{i omega t}] every mean of a product is
//! mean(x*y) = Re(X conj(Y))/2, so with u = (H, A) the complex heave and
//! pitch amplitudes, mean T = Re(u^H K_T u) and mean P = Re(u^H K_P u) for
//! two 2 x 2 complex matrices built here once per (section, frequency).
//! Everything is per unit span, SI units.

use super::theodorsen::theodorsen;
use nalgebra::Complex;
use std::f64::consts::PI;

/// A 2 x 2 complex matrix of a mean quadratic form Re(u^H K u).
pub(crate) type Form = [[Complex<f64>; 2]; 2];

/// One rigid section in one harmonic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Semichord b (m).
    pub semichord: f64,
    /// Free-stream speed U (m/s), > 0.
    pub speed: f64,
    /// Angular frequency omega (rad/s), > 0.
    pub omega: f64,
    /// Fluid density rho (kg/m^3).
    pub density: f64,
    /// Pivot a, in semichords aft of mid-chord.
    pub pivot: f64,
}

/// The mean thrust and mean input power forms of a section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionForms {
    /// Mean thrust per unit span (N/m) = Re(u^H K u).
    pub thrust: Form,
    /// Mean input power per unit span (W/m) = Re(u^H K u).
    pub power: Form,
}

impl Section {
    /// Reduced frequency k = omega*b/U.
    pub fn reduced_frequency(&self) -> f64 {
        self.omega * self.semichord / self.speed
    }

    /// Garrick's mean thrust and power as quadratic forms in u = (H, A):
    /// H the heave amplitude (m, positive down), A the pitch amplitude (rad,
    /// nose up).
    pub fn forms(&self) -> SectionForms {
        let Section {
            semichord: b,
            speed: u,
            omega: w,
            density: rho,
            pivot: a,
        } = *self;
        let c = theodorsen(self.reduced_frequency());
        let iw = Complex::new(0.0, w);
        let nc = PI * rho * b * b;
        let circ = 2.0 * PI * rho * u * b * c;
        // Coefficient rows on (H, A) of Q, L, M and the suction root.
        let q = [iw, u + b * (0.5 - a) * iw];
        let l = [
            -nc * w * w + circ * q[0],
            nc * (iw * u + b * a * w * w) + circ * q[1],
        ];
        let m = [
            -nc * b * a * w * w + circ * b * (a + 0.5) * q[0],
            nc * (-iw * u * b * (0.5 - a) + b * b * (0.125 + a * a) * w * w)
                + circ * b * (a + 0.5) * q[1],
        ];
        let sigma = [2.0 * c * q[0], 2.0 * c * q[1] - b * iw];
        let zero = Complex::new(0.0, 0.0);
        let mut thrust = [[zero; 2]; 2];
        let mut power = [[zero; 2]; 2];
        for (row, si) in thrust.iter_mut().zip(sigma) {
            for (k, sj) in row.iter_mut().zip(sigma) {
                *k = PI * rho * b / 4.0 * si.conj() * sj;
            }
        }
        for i in 0..2 {
            // -mean(L*alpha): row A; mean(L*h'): row H; -mean(M*alpha'): row A.
            thrust[1][i] -= 0.5 * l[i];
            power[0][i] += 0.5 * iw.conj() * l[i];
            power[1][i] -= 0.5 * iw.conj() * m[i];
        }
        SectionForms { thrust, power }
    }
}

/// Re(u^H K u).
pub fn mean(k: &Form, u: &[Complex<f64>; 2]) -> f64 {
    let mut s = 0.0;
    for i in 0..2 {
        for j in 0..2 {
            s += (u[i].conj() * k[i][j] * u[j]).re;
        }
    }
    s
}

/// d Re(u^H K u) along du: Re(du^H (K + K^H) u).
pub(crate) fn mean_derivative(k: &Form, u: &[Complex<f64>; 2], du: &[Complex<f64>; 2]) -> f64 {
    let mut s = 0.0;
    for i in 0..2 {
        for j in 0..2 {
            s += (du[i].conj() * (k[i][j] + k[j][i].conj()) * u[j]).re;
        }
    }
    s
}
