//! Strain-energy split of a mode by element family and kind.
//!
//! `K = sum_e A_e^T K_e A_e` (the load term of `Pi` is linear and adds nothing), so the modal
//! strain energy `1/2 phi^T K phi` is exactly the sum of the element parts `1/2 phi_e^T K_e
//! phi_e`, with `phi_e` the element's slice of `phi`. Bars split into ribbon stretching and
//! shearing ([`BarKind`]), hinges into bending and twisting ([`HingeKind`]). In a pre-stressed
//! state a part can be negative (the geometric term of a compressed bar), so fractions can lie
//! outside `[0, 1]`; they still sum to one. This is the stretching/bending ratio of Tu & Filipov,
//! Fig. 4(a) (shaded: bars, blank: hinges).

use super::stiffness::check_configuration;
use super::ModalError;
use crate::model::{BarKind, HingeKind, Model};
use faer::MatRef;
use nalgebra::{SMatrix, SVector};
use serde::Serialize;

/// Modal strain energy parts `1/2 phi_e^T K_e phi_e`, J per m^2 of modal amplitude (for a
/// unit-norm `phi`, J).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ModeEnergy {
    /// Bars along ribbons (`BarKind::Ribbon`): stretching/compression.
    pub ribbon: f64,
    /// Bars across squares (`BarKind::Shear`): in-plane shear.
    pub shear: f64,
    /// Bars of kind `Generic`.
    pub other_bars: f64,
    /// Hinges across ribbons (`HingeKind::Bending`).
    pub bending: f64,
    /// Hinges on diagonals (`HingeKind::Twisting`).
    pub twisting: f64,
    /// Hinges of kind `Generic`.
    pub other_hinges: f64,
    /// Active bars (SMA springs).
    pub actuators: f64,
}

/// The parts of a [`ModeEnergy`] divided by its total; they sum to one.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct EnergyFractions {
    /// All bars (stretching, the paper's shaded area).
    pub bars: f64,
    /// All hinges (bending and twisting, the paper's blank area).
    pub hinges: f64,
    /// Active bars.
    pub actuators: f64,
    /// Ribbon bars.
    pub ribbon: f64,
    /// Shear bars.
    pub shear: f64,
    /// Generic bars.
    pub other_bars: f64,
    /// Bending hinges.
    pub bending: f64,
    /// Twisting hinges.
    pub twisting: f64,
    /// Generic hinges.
    pub other_hinges: f64,
}

impl ModeEnergy {
    /// Bar part (ribbon + shear + generic).
    pub fn bars(&self) -> f64 {
        self.ribbon + self.shear + self.other_bars
    }

    /// Hinge part (bending + twisting + generic).
    pub fn hinges(&self) -> f64 {
        self.bending + self.twisting + self.other_hinges
    }

    /// Total modal strain energy `1/2 phi^T K phi` (the sum of all parts).
    pub fn total(&self) -> f64 {
        self.bars() + self.hinges() + self.actuators
    }

    /// Each part over the total; `None` when the total is zero or not finite (rigid modes).
    pub fn fractions(&self) -> Option<EnergyFractions> {
        let t = self.total();
        if !(t.is_finite() && t != 0.0) {
            return None;
        }
        Some(EnergyFractions {
            bars: self.bars() / t,
            hinges: self.hinges() / t,
            actuators: self.actuators / t,
            ribbon: self.ribbon / t,
            shear: self.shear / t,
            other_bars: self.other_bars / t,
            bending: self.bending / t,
            twisting: self.twisting / t,
            other_hinges: self.other_hinges / t,
        })
    }
}

/// `1/2 phi_e^T K_e phi_e` for every column of `modes`, with `K_e` (`D x D`) the element matrix.
fn accumulate<const N: usize, const D: usize>(
    nodes: &[usize; N],
    ke: &SMatrix<f64, D, D>,
    modes: MatRef<'_, f64>,
    mut add: impl FnMut(usize, f64),
) {
    for j in 0..modes.ncols() {
        let phi = SVector::<f64, D>::from_fn(|r, _| modes[(3 * nodes[r / 3] + r % 3, j)]);
        add(j, 0.5 * phi.dot(&(ke * phi)));
    }
}

fn check_modes(model: &Model, modes: MatRef<'_, f64>) -> Result<(), ModalError> {
    if modes.nrows() != model.dof_count() {
        return Err(ModalError::ConfigurationLength {
            found: modes.nrows(),
            expected: model.dof_count(),
        });
    }
    Ok(())
}

/// Energy split of every column of `modes` (`3 n x m`) at configuration `x` (after
/// [`Model::validate`]). Each element matrix is computed once and applied to all modes.
pub fn energy_splits(
    model: &Model,
    x: &[f64],
    modes: MatRef<'_, f64>,
) -> Result<Vec<ModeEnergy>, ModalError> {
    model.validate()?;
    check_configuration(model, x)?;
    check_modes(model, modes)?;
    let mut out = vec![ModeEnergy::default(); modes.ncols()];
    for (i, b) in model.bars.iter().enumerate() {
        let ke = b.derivatives(x, true).map_err(|e| e.at(i))?.2.unwrap_or_else(SMatrix::zeros);
        accumulate(&b.nodes, &ke, modes, |j, e| {
            let m = &mut out[j];
            match b.kind {
                BarKind::Ribbon => m.ribbon += e,
                BarKind::Shear => m.shear += e,
                BarKind::Generic => m.other_bars += e,
            }
        });
    }
    for (i, a) in model.actuators.iter().enumerate() {
        let ke = a.derivatives(x, true).map_err(|e| e.at(i))?.2.unwrap_or_else(SMatrix::zeros);
        for (j, m) in out.iter_mut().enumerate() {
            // the ends' motion W phi (6 entries)
            let end = |e: usize, r: usize| {
                let at = &a.ends[e];
                (at.nodes().iter().zip(at.weights()))
                    .map(|(&n, &w)| w * modes[(3 * n + r, j)])
                    .sum::<f64>()
            };
            let phi = SVector::<f64, 6>::from_fn(|r, _| end(r / 3, r % 3));
            m.actuators += 0.5 * phi.dot(&(ke * phi));
        }
    }
    for (i, h) in model.hinges.iter().enumerate() {
        let ke = h.derivatives(x, true).map_err(|e| e.at(i))?.2.unwrap_or_else(SMatrix::zeros);
        accumulate(&h.nodes, &ke, modes, |j, e| {
            let m = &mut out[j];
            match h.kind {
                HingeKind::Bending => m.bending += e,
                HingeKind::Twisting => m.twisting += e,
                HingeKind::Generic => m.other_hinges += e,
            }
        });
    }
    Ok(out)
}

/// Energy split of one mode shape `phi` (length `3 n`) at configuration `x`.
pub fn energy_split(model: &Model, x: &[f64], phi: &[f64]) -> Result<ModeEnergy, ModalError> {
    let modes = MatRef::from_column_major_slice(phi, phi.len(), 1);
    Ok(energy_splits(model, x, modes)?[0])
}
