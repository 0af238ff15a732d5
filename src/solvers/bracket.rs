//! One-dimensional bracketing: Brent's root finding on a sign change and a
//! golden-section search for a maximum (Brent 1973, *Algorithms for
//! Minimization without Derivatives*, chapters 4 and 5).
//!
//! Both work on caller-defined points: `probe(t)` evaluates the function at
//! `t` and returns a point carrying `t` and whatever else the caller needs,
//! or `None` when the value there is not finite (the search then stops with
//! `None`), or an error, which is passed through. Nothing here knows what
//! the function means.

/// A point of a bracketing search: where it was taken and the value whose
/// sign [`brent_boundary`] follows.
pub trait Probe: Copy {
    /// The abscissa.
    fn at(&self) -> f64;
    /// The function value there.
    fn value(&self) -> f64;
}

/// Brent's root finding between `a` (value <= 0) and `b` (value > 0), to a
/// bracket no wider than `tol` (> 0), in at most 200 probes. Returns the
/// end of the final bracket on the non-positive side and every probed point
/// with value <= 0 (in probe order); `None` when `probe` returns `None`.
pub fn brent_boundary<P: Probe, E>(
    probe: &mut impl FnMut(f64) -> Result<Option<P>, E>,
    a: P,
    b: P,
    tol: f64,
) -> Result<Option<(P, Vec<P>)>, E> {
    let mut seen = Vec::new();
    let (mut a, mut b) = (a, b);
    let mut c = a;
    let mut d = b.at() - a.at();
    let mut e = d;
    for _ in 0..200 {
        if (b.value() > 0.0) == (c.value() > 0.0) {
            c = a;
            d = b.at() - a.at();
            e = d;
        }
        if c.value().abs() < b.value().abs() {
            a = b;
            b = c;
            c = a;
        }
        let tol1 = 2.0 * f64::EPSILON * b.at().abs() + 0.5 * tol;
        let xm = 0.5 * (c.at() - b.at());
        if xm.abs() <= tol1 || b.value() == 0.0 {
            return Ok(Some((non_positive(b, c), seen)));
        }
        (d, e) = brent_step(&a, &b, &c, xm, tol1, d, e);
        a = b;
        let t = if d.abs() > tol1 {
            b.at() + d
        } else {
            b.at() + tol1.copysign(xm)
        };
        let Some(p) = probe(t)? else {
            return Ok(None);
        };
        if p.value() <= 0.0 {
            seen.push(p);
        }
        b = p;
    }
    Ok(Some((non_positive(b, c), seen)))
}

fn non_positive<P: Probe>(b: P, c: P) -> P {
    if b.value() <= 0.0 {
        b
    } else {
        c
    }
}

/// One step of Brent's method: inverse quadratic (or secant) interpolation
/// when it stays well inside the bracket and shrinks fast enough, else
/// bisection. Returns the new (step, previous step).
fn brent_step<P: Probe>(a: &P, b: &P, c: &P, xm: f64, tol1: f64, d: f64, e: f64) -> (f64, f64) {
    if e.abs() < tol1 || a.value().abs() <= b.value().abs() {
        return (xm, xm);
    }
    let s = b.value() / a.value();
    let (mut p, mut q);
    if a.at() == c.at() {
        p = 2.0 * xm * s;
        q = 1.0 - s;
    } else {
        let qa = a.value() / c.value();
        let r = b.value() / c.value();
        p = s * (2.0 * xm * qa * (qa - r) - (b.at() - a.at()) * (r - 1.0));
        q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
    }
    if p > 0.0 {
        q = -q;
    }
    p = p.abs();
    let min1 = 3.0 * xm * q - (tol1 * q).abs();
    let min2 = (e * q).abs();
    if 2.0 * p < min1.min(min2) {
        (p / q, d)
    } else {
        (xm, xm)
    }
}

/// Golden-section search for the largest `score` on [a, b] (a < b), until
/// the bracket is no wider than `tol` (> 0). Returns the best of the two
/// final interior points; `None` when `probe` returns `None`.
pub(crate) fn golden_max<P, E>(
    probe: &mut impl FnMut(f64) -> Result<Option<P>, E>,
    score: impl Fn(&P) -> f64,
    a: f64,
    b: f64,
    tol: f64,
) -> Result<Option<P>, E> {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (a, b);
    let mut x1 = b - g * (b - a);
    let mut x2 = a + g * (b - a);
    let Some(mut p1) = probe(x1)? else {
        return Ok(None);
    };
    let Some(mut p2) = probe(x2)? else {
        return Ok(None);
    };
    while b - a > tol {
        if score(&p1) >= score(&p2) {
            b = x2;
            x2 = x1;
            p2 = p1;
            x1 = b - g * (b - a);
            let Some(p) = probe(x1)? else {
                return Ok(None);
            };
            p1 = p;
        } else {
            a = x1;
            x1 = x2;
            p1 = p2;
            x2 = a + g * (b - a);
            let Some(p) = probe(x2)? else {
                return Ok(None);
            };
            p2 = p;
        }
    }
    Ok(Some(if score(&p1) >= score(&p2) { p1 } else { p2 }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::convert::Infallible;

    #[derive(Debug, Clone, Copy)]
    struct Pt(f64, f64);

    impl Probe for Pt {
        fn at(&self) -> f64 {
            self.0
        }
        fn value(&self) -> f64 {
            self.1
        }
    }

    type Count = std::rc::Rc<std::cell::Cell<usize>>;

    /// `f` as a probe, and the count of its calls.
    fn counted(
        f: impl Fn(f64) -> f64,
    ) -> (impl FnMut(f64) -> Result<Option<Pt>, Infallible>, Count) {
        let n = Count::default();
        let m = n.clone();
        (
            move |t| {
                m.set(m.get() + 1);
                Ok(Some(Pt(t, f(t))))
            },
            n,
        )
    }

    #[test]
    fn brent_finds_sqrt_two_on_its_feasible_side() {
        let f = |t: f64| t * t - 2.0;
        let (mut probe, n) = counted(f);
        let tol = 1e-12;
        let (end, seen) = brent_boundary(&mut probe, Pt(1.0, f(1.0)), Pt(2.0, f(2.0)), tol)
            .unwrap()
            .unwrap();
        let root = 2f64.sqrt();
        assert!(end.value() <= 0.0);
        assert!(end.at() <= root && root - end.at() <= tol, "{}", end.at());
        assert!(seen.iter().all(|p| p.value() <= 0.0 && p.at() < root));
        // Superlinear: far fewer probes than the 40 bisection would take.
        assert!(n.get() < 20, "{} probes", n.get());
    }

    #[test]
    fn brent_handles_a_decreasing_function_and_a_kink() {
        // Root of cos on [0, 2] at pi/2, with the bracket given as
        // (non-positive, positive) = (2, 0).
        let f = |t: f64| -t.cos();
        let (mut probe, _) = counted(f);
        let (end, _) = brent_boundary(&mut probe, Pt(0.0, f(0.0)), Pt(2.0, f(2.0)), 1e-10)
            .unwrap()
            .unwrap();
        let root = std::f64::consts::FRAC_PI_2;
        assert!(end.value() <= 0.0 && (end.at() - root).abs() <= 1e-10);
        // |t - 0.3| - 0.1 has a kink between its roots: the one in [0.35, 1].
        let g = |t: f64| (t - 0.3).abs() - 0.1;
        let (mut probe, _) = counted(g);
        let (end, _) = brent_boundary(&mut probe, Pt(0.35, g(0.35)), Pt(1.0, g(1.0)), 1e-12)
            .unwrap()
            .unwrap();
        assert!(end.value() <= 0.0 && (end.at() - 0.4).abs() <= 1e-12);
    }

    #[test]
    fn brent_stops_on_a_non_finite_value() {
        let mut probe =
            |t: f64| -> Result<Option<Pt>, Infallible> { Ok((t < 1.5).then_some(Pt(t, t - 1.7))) };
        let out = brent_boundary(&mut probe, Pt(1.0, -0.7), Pt(2.0, 0.3), 1e-12).unwrap();
        assert!(out.is_none());
    }

    #[test]
    fn golden_finds_the_maximum_of_a_unimodal_function() {
        // sin on [0, 3] peaks at pi/2; a brute-force scan agrees. Near a
        // maximum the value changes only quadratically, so its place is
        // known to about sqrt(f64::EPSILON), not to the bracket width.
        let (mut probe, _) = counted(f64::sin);
        let best = golden_max(&mut probe, |p: &Pt| p.value(), 0.0, 3.0, 1e-9)
            .unwrap()
            .unwrap();
        assert!((best.at() - std::f64::consts::FRAC_PI_2).abs() < 1e-7);
        let scan = (0..=3000)
            .map(|i| (i as f64 * 1e-3).sin())
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(best.value() >= scan - 1e-12);
    }

    #[test]
    fn golden_ignores_points_the_score_rules_out() {
        // Score -inf beyond 1.2: the constrained maximum of t on [0, 2]
        // sits at the edge of the allowed part.
        let (mut probe, _) = counted(|t| t);
        let score = |p: &Pt| {
            if p.at() <= 1.2 {
                p.value()
            } else {
                f64::NEG_INFINITY
            }
        };
        let best = golden_max(&mut probe, score, 0.0, 2.0, 1e-10)
            .unwrap()
            .unwrap();
        assert!(best.at() <= 1.2 && 1.2 - best.at() < 1e-9, "{}", best.at());
    }
}
