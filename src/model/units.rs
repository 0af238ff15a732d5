//! Angle units kept apart by type: [`Deg`] (the edges: files, the command
//! line, Python, reports) and [`Rad`] (the library inside), and
//! [`Quantity`], a gait input's value with its unit, so that a call that
//! takes one says which unit it holds.

/// An angle in degrees.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default)]
pub struct Deg(pub f64);

/// An angle in radians.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default)]
pub struct Rad(pub f64);

impl From<Deg> for Rad {
    fn from(d: Deg) -> Rad {
        Rad(d.0.to_radians())
    }
}

impl From<Rad> for Deg {
    fn from(r: Rad) -> Deg {
        Deg(r.0.to_degrees())
    }
}

/// A gait input's value with its unit: an angle (theta_max, delta) in
/// degrees or radians, or a plain number (Nc, Ns). Made from a [`Deg`], a
/// [`Rad`] or an `f64` by `into()`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quantity {
    /// An angle in degrees.
    Deg(f64),
    /// An angle in radians.
    Rad(f64),
    /// A plain number.
    Number(f64),
}

impl From<Deg> for Quantity {
    fn from(d: Deg) -> Quantity {
        Quantity::Deg(d.0)
    }
}

impl From<Rad> for Quantity {
    fn from(r: Rad) -> Quantity {
        Quantity::Rad(r.0)
    }
}

impl From<f64> for Quantity {
    fn from(v: f64) -> Quantity {
        Quantity::Number(v)
    }
}

impl Quantity {
    /// Whether it is an angle (in either unit).
    pub fn is_angle(self) -> bool {
        !matches!(self, Quantity::Number(_))
    }

    /// In library units: radians for an angle.
    pub fn internal(self) -> f64 {
        match self {
            Quantity::Deg(v) => v.to_radians(),
            Quantity::Rad(v) | Quantity::Number(v) => v,
        }
    }

    /// In edge units: degrees for an angle.
    pub fn user(self) -> f64 {
        match self {
            Quantity::Rad(v) => v.to_degrees(),
            Quantity::Deg(v) | Quantity::Number(v) => v,
        }
    }

    /// The number in its own unit.
    pub(crate) fn amount(self) -> f64 {
        match self {
            Quantity::Deg(v) | Quantity::Rad(v) | Quantity::Number(v) => v,
        }
    }

    /// `v` in this quantity's unit.
    pub(crate) fn with(self, v: f64) -> Quantity {
        match self {
            Quantity::Deg(_) => Quantity::Deg(v),
            Quantity::Rad(_) => Quantity::Rad(v),
            Quantity::Number(_) => Quantity::Number(v),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_angle_reads_alike_in_either_unit_and_a_number_is_left_as_it_is() {
        let half_pi = std::f64::consts::FRAC_PI_2;
        assert_eq!(Quantity::from(Deg(90.0)).internal(), half_pi);
        assert_eq!(Quantity::from(Rad(half_pi)).user(), 90.0);
        assert_eq!(Rad::from(Deg(180.0)), Rad(std::f64::consts::PI));
        assert_eq!(Deg::from(Rad(std::f64::consts::PI)), Deg(180.0));
        let n = Quantity::from(0.2);
        assert!(!n.is_angle() && n.internal() == 0.2 && n.user() == 0.2);
        assert!(Quantity::from(Deg(1.0)).is_angle() && Quantity::from(Rad(1.0)).is_angle());
        assert_eq!(Quantity::from(Deg(1.0)).with(2.5), Quantity::Deg(2.5));
    }
}
