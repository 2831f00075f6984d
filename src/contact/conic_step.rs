//! One conic step with its program, bringing in the pairs left out of it that the step
//! would make penetrate.

use super::condense::Condenser;
use super::pairs::{Mode, Pair};
use super::program::{Program, StepError, StepInput, StepOutput};
use super::tray::TrayData;
use crate::model::Assembler;

/// One conic step with its program and the pairs left out of it (see
/// [`CANDIDATE_DISTANCE`]).
pub(super) struct ConicStep<'a> {
    pub asm: &'a Assembler,
    pub condenser: &'a mut Option<Condenser>,
    pub program: &'a mut Program,
    pub pairs: &'a [Pair],
    pub modes: &'a [Mode],
    pub tray: Option<&'a TrayData>,
    pub included: &'a mut [bool],
    pub condense: bool,
}

impl ConicStep<'_> {
    /// Solves the step (condensed when the program is) with the free gradient `rf`; a pair
    /// left out that the step would make penetrate is brought in and the step solved again,
    /// so the step is that of the program with every pair.
    pub fn solve(&mut self, inp: &StepInput, rf: &[f64]) -> Result<StepOutput, StepError> {
        loop {
            let condensed = match self.program.condensed_dofs() {
                None => None,
                Some(dofs) => {
                    if self.condenser.is_none() {
                        *self.condenser = Some(Condenser::new(self.asm).map_err(StepError::Other)?);
                    }
                    let c = self.condenser.as_mut().expect("made above");
                    Some(
                        c.condense(self.asm, inp.values, inp.shift, rf, dofs)
                            .map_err(StepError::Other)?,
                    )
                }
            };
            let cd = self.condenser.as_ref();
            let with = StepInput { condensed: cd.zip(condensed.as_ref()), ..*inp };
            let step = self.program.solve(self.pairs, &with)?;
            let missed = self.program.missed(self.pairs, inp.gaps, &step.d);
            if missed.is_empty() {
                return Ok(step);
            }
            missed.iter().for_each(|&j| self.included[j] = true);
            *self.program = Program::new(
                self.asm,
                self.pairs,
                self.modes,
                self.tray,
                self.included,
                self.condense,
            );
        }
    }
}
