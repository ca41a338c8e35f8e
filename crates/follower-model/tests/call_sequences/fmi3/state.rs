//! The expected outcome of the FMU-state calls (`fmi3GetFMUState`, `fmi3FreeFMUState`, and the
//! round trip through `fmi3SerializeFMUState` / `fmi3DeserializeFMUState` / `fmi3SetFMUState`).

use super::*;

impl World<'_> {
    pub(super) fn get_state(&mut self, c: Inst, slot: Option<StateRef>) -> Outcome {
        let c = self.comp(c);
        let mut handle = slot.map_or(std::ptr::null_mut(), |s| self.state(s));
        let before = handle;
        let p: *mut FmuState = if slot.is_some() {
            &mut handle
        } else {
            std::ptr::null_mut()
        };
        // SAFETY: p is a writable handle or null; the instance is looked up.
        let status = unsafe { fmi3GetFMUState(c, p) };
        let want = match self.allowed(c, allowed::ANY) {
            Err(e) => e,
            Ok(_) if slot.is_none() => ERROR,
            Ok(_) => OK,
        };
        self.check("fmi3GetFMUState", c, status, want)?;
        if want == OK {
            let m = self.live.get_mut(&c.addr()).unwrap();
            if m.states.contains_key(&before.addr()) {
                expect!(
                    handle == before,
                    "a live state was not overwritten in place"
                );
            } else {
                // A new state (its address may be that of a freed one).
                expect!(
                    !handle.is_null() && !m.states.contains_key(&handle.addr()),
                    "no new state handle"
                );
            }
            m.states.insert(handle.addr(), m.now);
            self.handles.push(handle);
        }
        Ok(())
    }

    pub(super) fn free_state(&mut self, c: Inst, slot: Option<StateRef>) -> Outcome {
        let c = self.comp(c);
        let mut handle = slot.map_or(std::ptr::null_mut(), |s| self.state(s));
        let before = handle;
        let p: *mut FmuState = if slot.is_some() {
            &mut handle
        } else {
            std::ptr::null_mut()
        };
        // SAFETY: p is a writable handle or null; the instance is looked up.
        let status = unsafe { fmi3FreeFMUState(c, p) };
        let want = match self.allowed(c, allowed::ANY) {
            Err(e) => e,
            Ok(_) if slot.is_none() => ERROR,
            Ok(_) if before.is_null() => OK,
            Ok(m) if m.states.contains_key(&before.addr()) => OK,
            Ok(_) => ERROR,
        };
        self.check("fmi3FreeFMUState", c, status, want)?;
        if want == OK && !before.is_null() {
            self.live
                .get_mut(&c.addr())
                .unwrap()
                .states
                .remove(&before.addr());
            expect!(handle.is_null(), "the freed handle was not set to null");
        }
        Ok(())
    }

    pub(super) fn round_trip(&mut self, c: Inst, s: StateRef) -> Outcome {
        let c = self.comp(c);
        let s = self.state(s);
        let mut size = 0usize;
        // SAFETY: size is writable; the instance and state are looked up.
        let status = unsafe { fmi3SerializedFMUStateSize(c, s, &mut size) };
        let want = match self.allowed(c, allowed::ANY) {
            Err(e) => e,
            Ok(m) if m.states.contains_key(&s.addr()) => OK,
            Ok(_) => ERROR,
        };
        self.check("fmi3SerializedFMUStateSize", c, status, want)?;
        if want != OK {
            return Ok(());
        }
        let mut bytes = vec![0u8; size];
        // SAFETY: bytes holds size writable bytes.
        let status = unsafe { fmi3SerializeFMUState(c, s, bytes.as_mut_ptr(), size) };
        self.check("fmi3SerializeFMUState", c, status, OK)?;
        let mut fresh: FmuState = std::ptr::null_mut();
        // SAFETY: bytes holds size bytes; fresh is a writable handle.
        let status = unsafe { fmi3DeserializeFMUState(c, bytes.as_ptr(), size, &mut fresh) };
        self.check("fmi3DeserializeFMUState", c, status, OK)?;
        let m = self.live.get_mut(&c.addr()).unwrap();
        let snap = m.states[&s.addr()];
        expect!(
            !fresh.is_null() && !m.states.contains_key(&fresh.addr()),
            "no new handle"
        );
        m.states.insert(fresh.addr(), snap);
        self.handles.push(fresh);
        Ok(())
    }
}
