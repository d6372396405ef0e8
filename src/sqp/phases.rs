//! The parts of one SQP iteration, separately callable at a fixed point, so the benchmarks
//! can time each (stencil evaluation with sparse assembly, the convexifying Cholesky
//! factorisation, the QP in Clarabel and by the active-set solve) as a function of N.
//! Not part of the stable interface.

use super::active_set::{ActiveGuess, ActiveSetQp};
use super::convexify::{Convexified, Convexifier};
use super::qp::{self, Elastic, QpInput, QpLayout, QpOutcome};
use super::{Settings, Structure};
use crate::nlp::{Assembly, Evaluation, Nlp};
use std::sync::Arc;

/// An iterate with its assembled derivatives.
pub struct Phases<'a> {
    nlp: &'a Nlp,
    asm: Arc<Assembly>,
    layout: Arc<QpLayout>,
    x: Vec<f64>,
    lambda: Vec<f64>,
    ev: Evaluation,
    /// The QP matrix at x.
    a: Vec<f64>,
    convexifier: Convexifier,
    settings: Settings,
}

impl<'a> Phases<'a> {
    /// Set up at (x, λ): sparsity patterns, symbolic factorisation, one evaluation.
    pub fn new(nlp: &'a Nlp, x: &[f64], lambda: &[f64]) -> Self {
        let Structure {
            asm,
            layout,
            symbolic,
            ..
        } = Structure::build(nlp, nlp.signature());
        let mut ev = Evaluation::default();
        asm.evaluate(nlp, x, lambda, &mut ev);
        let mut a = Vec::new();
        layout.matrix(&ev.jac, &mut a);
        let convexifier = Convexifier::new(symbolic);
        Self {
            nlp,
            asm,
            layout,
            a,
            x: x.to_vec(),
            lambda: lambda.to_vec(),
            ev,
            convexifier,
            settings: Settings::default(),
        }
    }

    /// The objective alone in f64 (what a line search evaluates).
    pub fn objective(&self) -> f64 {
        self.nlp.objective(&self.x)
    }

    /// Every stencil with dual numbers, scattered into the sparse gradient, Jacobian and
    /// Hessian of the Lagrangian, and the QP matrix filled from the Jacobian.
    pub fn evaluate(&mut self) -> f64 {
        self.asm
            .evaluate(self.nlp, &self.x, &self.lambda, &mut self.ev);
        self.layout.matrix(&self.ev.jac, &mut self.a);
        self.ev.f
    }

    /// The Hessian made positive definite (shift δ·W as needed) and factorised; returns δ.
    pub fn convexify(&mut self) -> Option<f64> {
        let mut h = self.ev.h.clone();
        self.factor(&mut h).map(|c| c.delta)
    }

    /// Factorise `h` as it is, or shifted by δ·W as the solver would (h is shifted in place).
    fn factor(&mut self, h: &mut [f64]) -> Option<Convexified> {
        if let Some(c) = self.convexifier.try_factor(h) {
            return Some(c);
        }
        self.convexifier
            .shift(h, &self.asm.h_diag, &self.nlp.metric, 0.0, &self.settings)
    }

    /// One QP: by the active-set solve (no rows guessed active: it adds the violated ones)
    /// if `active_set`, else by Clarabel, on the convexified Hessian. Returns the step's
    /// largest component.
    pub fn qp(&mut self, active_set: bool) -> Option<f64> {
        let mut h = self.ev.h.clone();
        let cx = self.factor(&mut h)?;
        let s = &self.settings;
        let b = self
            .layout
            .rhs(&self.x, &self.nlp.lower, &self.nlp.upper, &self.ev.c);
        let norm = |p: &[f64]| p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if active_set {
            let none = vec![0.0; self.layout.rows.len()];
            let qp = ActiveSetQp {
                layout: &self.layout,
                factor: &cx.factor,
                solved: &cx.solved,
                g: &self.ev.g,
                a: &self.a,
                b: &b,
                max_rows: s.active_set_max_rows,
            };
            let (p, _) = qp.solve(ActiveGuess::Previous { z: &none })?;
            return Some(norm(&p));
        }
        let inp = QpInput {
            layout: &self.layout,
            h: &h,
            g: &self.ev.g,
            a: &self.a,
            b: &b,
            tol: s.qp_tol,
            max_iter: s.qp_max_iterations,
        };
        match qp::solve(&inp, Elastic::Off, &mut qp::KeptSolvers::default()) {
            QpOutcome::Solved(q) => Some(norm(&q.p)),
            _ => None,
        }
    }
}
