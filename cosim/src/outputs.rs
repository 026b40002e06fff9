//! A component's Real outputs and parameters read in one `fmi2GetReal` call per
//! communication point, not one call per port (a call costs the FMU's checks of the
//! instance and its state whatever the number of values).

use super::{ConnectorKind, Part, VarType};
use crate::importer::{FmiError, Instance};

/// The ports of one component that one `fmi2GetReal` reads, the buffer it reads into, and
/// the component's other outputs and parameters (read one at a time).
#[derive(Debug, Clone, Default)]
pub(crate) struct RealOutputs {
    /// The Real ports that are not inputs, by index in the component's ports.
    pub(crate) ports: Vec<usize>,
    /// The other ports that are not inputs (Integer, Enumeration, Boolean, String).
    pub(crate) others: Vec<usize>,
    vrs: Vec<u32>,
    read: Vec<f64>,
}

impl RealOutputs {
    /// The ports of `part` that are not inputs, the Real ones apart.
    pub(crate) fn of(part: &Part) -> RealOutputs {
        let (ports, others): (Vec<usize>, Vec<usize>) = (0..part.ports.len())
            .filter(|&p| part.ports[p].kind != ConnectorKind::Input)
            .partition(|&p| part.ports[p].ty == VarType::Real);
        RealOutputs {
            vrs: ports.iter().map(|&p| part.ports[p].vr).collect(),
            read: vec![0.0; ports.len()],
            ports,
            others,
        }
    }

    /// Reads them all from `instance` into `values` (the component's port values).
    pub(crate) fn read(
        &mut self,
        instance: &mut Instance<'_>,
        values: &mut [f64],
    ) -> Result<(), FmiError> {
        if self.ports.is_empty() {
            return Ok(());
        }
        instance.get_real(&self.vrs, &mut self.read)?;
        for (&p, &v) in self.ports.iter().zip(&self.read) {
            values[p] = v;
        }
        Ok(())
    }
}
