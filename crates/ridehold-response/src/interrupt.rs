//! A caller's request to stop long work: a check that simulations and optimisations call
//! between their steps, so that an interactive front end (Python's Ctrl-C) can stop them.

/// A check called between the steps of long work (a block of simulated steps, an evaluation of
/// an optimisation): `true` stops the work with an `Interrupted` error. A plain function, so
/// that options holding one stay cheap to copy and to compare; it is called often (every
/// evaluation of an optimisation), so it should throttle any costly check of its own.
#[derive(Clone, Copy)]
pub struct Interrupt(pub fn() -> bool);

impl Interrupt {
    /// Whether the caller asks to stop.
    pub fn requested(self) -> bool {
        (self.0)()
    }
}

impl std::fmt::Debug for Interrupt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Interrupt")
    }
}

impl PartialEq for Interrupt {
    fn eq(&self, other: &Self) -> bool {
        std::ptr::fn_addr_eq(self.0, other.0)
    }
}

/// Whether `interrupt`, if any, asks to stop.
pub(crate) fn requested(interrupt: Option<Interrupt>) -> bool {
    interrupt.is_some_and(Interrupt::requested)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn always() -> bool {
        true
    }

    fn never() -> bool {
        false
    }

    #[test]
    fn an_interrupt_is_its_function() {
        assert!(requested(Some(Interrupt(always))));
        assert!(!requested(Some(Interrupt(never))));
        assert!(!requested(None));
        assert_eq!(Interrupt(always), Interrupt(always));
        assert_ne!(Interrupt(always), Interrupt(never));
    }
}
