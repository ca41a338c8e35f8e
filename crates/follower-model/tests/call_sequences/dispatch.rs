//! The expected outcome of each FMI 2.0 call: [`World::dispatch`] makes the real call and
//! predicts its status and log from the reference model, one arm per call variant.

use super::*;

impl World<'_> {
    // One arm per call variant (27, covering the 34 fmi2* functions), each self-contained: the
    // real call beside the model's prediction, sharing only `self` and the masks. Its length is the size of the API, not
    // entangled logic; one fn per arm would only repeat each variant's fields in a signature.
    pub(super) fn dispatch(
        &mut self,
        call: &Call,
    ) -> Result<(&'static str, Status, (Status, Logs)), String> {
        use allowed::*;
        // SAFETY (every call below): each array argument points to as many elements as its
        // length argument says, or is null; out-pointers point to writable memory or are null;
        // instance and state arguments may be anything (that is what is tested).
        Ok(match call {
            Call::GetTypesPlatform => {
                // SAFETY: no arguments; a static C string is returned.
                let s = unsafe { CStr::from_ptr(fmi2GetTypesPlatform()) };
                expect!(s == c"default", "fmi2GetTypesPlatform = {s:?}");
                ("fmi2GetTypesPlatform", OK, (OK, Logs::Nothing))
            }
            Call::GetVersion => {
                // SAFETY: as above.
                let s = unsafe { CStr::from_ptr(fmi2GetVersion()) };
                expect!(s == c"2.0", "fmi2GetVersion = {s:?}");
                ("fmi2GetVersion", OK, (OK, Logs::Nothing))
            }
            Call::SetDebugLogging { c, on, categories } => {
                let comp = self.comp(*c);
                let names: Vec<Option<CString>> = match categories {
                    Ok(v) => v
                        .iter()
                        .map(|n| n.map(|n| CString::new(n).unwrap()))
                        .collect(),
                    Err(_) => Vec::new(),
                };
                let ptrs: Vec<*const c_char> = names
                    .iter()
                    .map(|n| n.as_ref().map_or(std::ptr::null(), |n| n.as_ptr()))
                    .collect();
                let (n, p) = match categories {
                    Ok(_) => (ptrs.len(), ptrs.as_ptr()),
                    Err(n) => (*n, std::ptr::null()),
                };
                // SAFETY: see above.
                let got = unsafe { fmi2SetDebugLogging(comp, Boolean::from(*on), n, p) };
                let expect = self.check(comp, ANY, |m| {
                    let Ok(names) = categories else {
                        return Ok(ERROR);
                    };
                    let declared = [
                        "logEvents",
                        "logStatusWarning",
                        "logStatusError",
                        "logEnvelope",
                    ];
                    let mut picked = Vec::new();
                    for name in names {
                        match name.and_then(|n| declared.iter().position(|&d| d == n)) {
                            Some(i) => picked.push(i),
                            None => return Ok(ERROR),
                        }
                    }
                    if picked.is_empty() {
                        m.enabled = [*on; 4];
                    }
                    for i in picked {
                        m.enabled[i] = *on;
                    }
                    Ok(OK)
                })?;
                ("fmi2SetDebugLogging", got, expect)
            }
            Call::Instantiate(a) => self.instantiate(a)?,
            Call::FreeInstance(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above.
                unsafe { fmi2FreeInstance(comp) };
                self.live.remove(&comp.addr());
                ("fmi2FreeInstance", OK, (OK, Logs::Nothing))
            }
            Call::SetupExperiment { c, start, stop } => {
                let comp = self.comp(*c);
                let (defined, s) = (stop.is_some(), stop.unwrap_or(0.0));
                // SAFETY: see above.
                let got = unsafe {
                    fmi2SetupExperiment(comp, FALSE, 0.0, *start, Boolean::from(defined), s)
                };
                let expect = self.check(comp, SETUP, |m| {
                    if !start.is_finite() || stop.is_some_and(|s| !(s.is_finite() && s >= *start)) {
                        return Ok(ERROR);
                    }
                    m.now.time = *start;
                    m.stop = *stop;
                    Ok(OK)
                })?;
                ("fmi2SetupExperiment", got, expect)
            }
            Call::EnterInitializationMode(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above.
                let got = unsafe { fmi2EnterInitializationMode(comp) };
                let expect = self.check(comp, SETUP, |m| {
                    m.mode = Initialization;
                    Ok(OK)
                })?;
                ("fmi2EnterInitializationMode", got, expect)
            }
            Call::ExitInitializationMode(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above.
                let got = unsafe { fmi2ExitInitializationMode(comp) };
                let expect = self.check(comp, EXIT_INIT, |m| {
                    m.mode = StepComplete;
                    Ok(OK)
                })?;
                ("fmi2ExitInitializationMode", got, expect)
            }
            Call::Terminate(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above.
                let got = unsafe { fmi2Terminate(comp) };
                let expect = self.check(comp, TERMINATE, |m| {
                    m.mode = Terminated;
                    Ok(OK)
                })?;
                ("fmi2Terminate", got, expect)
            }
            Call::Reset(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above.
                let got = unsafe { fmi2Reset(comp) };
                let expect = self.check(comp, ANY, |m| {
                    m.mode = Instantiated;
                    m.now = start_snap();
                    m.stop = None;
                    Ok(OK)
                })?;
                ("fmi2Reset", got, expect)
            }
            Call::GetReal {
                c,
                vrs,
                null_vr,
                null_value,
            } => {
                let comp = self.comp(*c);
                let mut out = vec![f64::NAN; vrs.len()];
                // SAFETY: see above.
                let got = unsafe {
                    fmi2GetReal(
                        comp,
                        ptr(vrs, *null_vr),
                        vrs.len(),
                        ptr_mut(&mut out, *null_value),
                    )
                };
                let expect = self.check(comp, GET, |m| {
                    if !vrs.is_empty() && (*null_vr || *null_value) {
                        return Ok(ERROR);
                    }
                    if vrs
                        .iter()
                        .any(|&vr| variable(vr).is_none_or(|v| v.ty != VarType::Real))
                    {
                        return Ok(ERROR);
                    }
                    if vrs.iter().any(|&vr| !stored(vr) && overflows(&m.now, vr)) {
                        return Ok(ERROR);
                    }
                    if got == OK {
                        for (&vr, &x) in vrs.iter().zip(&out) {
                            if stored(vr) {
                                let want = m.now.values[vr as usize];
                                expect!(same(x, want), "fmi2GetReal vr {vr} = {x}, set {want}");
                            } else {
                                expect!(x.is_finite(), "fmi2GetReal output vr {vr} = {x}");
                            }
                        }
                    }
                    Ok(OK)
                })?;
                ("fmi2GetReal", got, expect)
            }
            Call::SetReal {
                c,
                pairs,
                null_vr,
                null_value,
            } => {
                let comp = self.comp(*c);
                let (vrs, xs): (Vec<u32>, Vec<f64>) = pairs.iter().copied().unzip();
                // SAFETY: see above.
                let got = unsafe {
                    fmi2SetReal(comp, ptr(&vrs, *null_vr), vrs.len(), ptr(&xs, *null_value))
                };
                let expect = self.check(comp, SET, |m| {
                    if !vrs.is_empty() && (*null_vr || *null_value) {
                        return Ok(ERROR);
                    }
                    for &(vr, x) in pairs {
                        let Some(v) = variable(vr) else {
                            return Ok(ERROR);
                        };
                        let fixed = v.causality == Causality::Parameter && m.mode == StepComplete;
                        if v.ty != VarType::Real
                            || v.causality == Causality::Output
                            || fixed
                            || !value_ok(v.name, x)
                        {
                            return Ok(ERROR);
                        }
                    }
                    for &(vr, x) in pairs {
                        m.now.values[vr as usize] = x;
                    }
                    Ok(OK)
                })?;
                ("fmi2SetReal", got, expect)
            }
            Call::GetInteger {
                c,
                vrs,
                null_vr,
                null_value,
            } => {
                let comp = self.comp(*c);
                let mut out = vec![-1; vrs.len()];
                // SAFETY: see above.
                let got = unsafe {
                    fmi2GetInteger(
                        comp,
                        ptr(vrs, *null_vr),
                        vrs.len(),
                        ptr_mut(&mut out, *null_value),
                    )
                };
                let expect = self.check(comp, GET, |_| {
                    if !vrs.is_empty() && (*null_vr || *null_value) {
                        return Ok(ERROR);
                    }
                    if vrs
                        .iter()
                        .any(|&vr| variable(vr).is_none_or(|v| v.ty != VarType::Integer))
                    {
                        return Ok(ERROR);
                    }
                    if got == OK {
                        for (&vr, &x) in vrs.iter().zip(&out) {
                            // limited: 4 bits; envelope_flags: the envelope's 6.
                            let n = if vr == follower_model::vars::Vr::Limited.raw() {
                                4
                            } else {
                                6
                            };
                            expect!(
                                (0..1 << n).contains(&x),
                                "vr {vr} = {x} is not a {n}-bit set"
                            );
                        }
                    }
                    Ok(OK)
                })?;
                ("fmi2GetInteger", got, expect)
            }
            Call::SetInteger {
                c,
                pairs,
                null_vr,
                null_value,
            } => {
                let comp = self.comp(*c);
                let (vrs, xs): (Vec<u32>, Vec<i32>) = pairs.iter().copied().unzip();
                // SAFETY: see above.
                let got = unsafe {
                    fmi2SetInteger(comp, ptr(&vrs, *null_vr), vrs.len(), ptr(&xs, *null_value))
                };
                // The only Integer variable is an output: every non-empty call is an error.
                let expect =
                    self.check(comp, SET, |_| Ok(if vrs.is_empty() { OK } else { ERROR }))?;
                ("fmi2SetInteger", got, expect)
            }
            Call::Absent {
                which,
                c,
                vrs,
                null_vr,
                null_value,
            } => {
                let comp = self.comp(*c);
                let n = vrs.len();
                let v = ptr(vrs, *null_vr);
                let mut bools = vec![0 as Boolean; n];
                let mut strs = vec![std::ptr::null::<c_char>(); n];
                // SAFETY: see above.
                let (function, got, modes) = unsafe {
                    match which {
                        Absent::GetBoolean => (
                            "fmi2GetBoolean",
                            fmi2GetBoolean(comp, v, n, ptr_mut(&mut bools, *null_value)),
                            GET,
                        ),
                        Absent::SetBoolean => (
                            "fmi2SetBoolean",
                            fmi2SetBoolean(comp, v, n, ptr(&bools, *null_value)),
                            SET,
                        ),
                        Absent::GetString => (
                            "fmi2GetString",
                            fmi2GetString(comp, v, n, ptr_mut(&mut strs, *null_value)),
                            GET,
                        ),
                        Absent::SetString => (
                            "fmi2SetString",
                            fmi2SetString(comp, v, n, ptr(&strs, *null_value)),
                            SET,
                        ),
                    }
                };
                // The one Boolean variable, in_envelope, is an output: it can be read, never set.
                let readable = *which == Absent::GetBoolean
                    && !*null_vr
                    && !*null_value
                    && vrs
                        .iter()
                        .all(|&vr| variable(vr).is_some_and(|v| v.ty == VarType::Boolean));
                let expect = self.check(comp, modes, |_| {
                    Ok(if n == 0 || readable { OK } else { ERROR })
                })?;
                (function, got, expect)
            }
            Call::GetFmuState { c, slot } => {
                let comp = self.comp(*c);
                let before = slot.map_or(std::ptr::null_mut(), |s| self.state(s));
                let mut var = before;
                let p: *mut FmuState = if slot.is_some() {
                    &mut var
                } else {
                    std::ptr::null_mut()
                };
                // SAFETY: see above.
                let got = unsafe { fmi2GetFMUstate(comp, p) };
                let expect = self.check(comp, ANY, |m| {
                    if slot.is_none() {
                        return Ok(ERROR);
                    }
                    put_state(m, before, var, m.now)?;
                    Ok(OK)
                })?;
                if got == OK {
                    self.handles.push(var);
                }
                ("fmi2GetFMUstate", got, expect)
            }
            Call::SetFmuState { c, s } => {
                let comp = self.comp(*c);
                let s = self.state(*s);
                // SAFETY: see above.
                let got = unsafe { fmi2SetFMUstate(comp, s) };
                let expect = self.check(comp, ANY, |m| match m.states.get(&s.addr()) {
                    Some(snap) if !s.is_null() => {
                        m.now = *snap;
                        Ok(OK)
                    }
                    _ => Ok(ERROR),
                })?;
                ("fmi2SetFMUstate", got, expect)
            }
            Call::FreeFmuState { c, slot } => {
                let comp = self.comp(*c);
                let before = slot.map_or(std::ptr::null_mut(), |s| self.state(s));
                let mut var = before;
                let p: *mut FmuState = if slot.is_some() {
                    &mut var
                } else {
                    std::ptr::null_mut()
                };
                // SAFETY: see above.
                let got = unsafe { fmi2FreeFMUstate(comp, p) };
                let expect = self.check(comp, ANY, |m| {
                    if slot.is_none() {
                        return Ok(ERROR);
                    }
                    if before.is_null() {
                        return Ok(OK);
                    }
                    if m.states.remove(&before.addr()).is_some() {
                        expect!(var.is_null(), "fmi2FreeFMUstate left *FMUstate = {var:?}");
                        Ok(OK)
                    } else {
                        expect!(
                            var == before,
                            "a rejected fmi2FreeFMUstate changed *FMUstate"
                        );
                        Ok(ERROR)
                    }
                })?;
                ("fmi2FreeFMUstate", got, expect)
            }
            Call::SerializedSize { c, s, null_size } => {
                let comp = self.comp(*c);
                let s = self.state(*s);
                let mut size = 0usize;
                let p: *mut usize = if *null_size {
                    std::ptr::null_mut()
                } else {
                    &mut size
                };
                // SAFETY: see above.
                let got = unsafe { fmi2SerializedFMUstateSize(comp, s, p) };
                let expect = self.check(comp, ANY, |m| {
                    if *null_size || s.is_null() || !m.states.contains_key(&s.addr()) {
                        return Ok(ERROR);
                    }
                    if got == OK {
                        expect!(size == serialized_len(), "serialized size {size}");
                    }
                    Ok(OK)
                })?;
                ("fmi2SerializedFMUstateSize", got, expect)
            }
            Call::Serialize { c, s, room } => {
                let comp = self.comp(*c);
                let s = self.state(*s);
                let need = serialized_len();
                let size = (need as isize + room.unwrap_or(0)).max(0) as usize;
                let mut buf = vec![0u8; size];
                let p = ptr_mut(&mut buf, room.is_none());
                // SAFETY: see above.
                let got = unsafe { fmi2SerializeFMUstate(comp, s, p, size) };
                let mut made = None;
                let expect = self.check(comp, ANY, |m| {
                    let Some(snap) = m.states.get(&s.addr()).filter(|_| !s.is_null()) else {
                        return Ok(ERROR);
                    };
                    if size < need || room.is_none() {
                        return Ok(ERROR);
                    }
                    if got == OK {
                        check_layout(&buf[..need], snap)?;
                        made = Some(*snap);
                    }
                    Ok(OK)
                })?;
                if let Some(snap) = made {
                    buf.truncate(need);
                    self.buffers.push(Buffer { bytes: buf, snap });
                }
                ("fmi2SerializeFMUstate", got, expect)
            }
            Call::Deserialize {
                c,
                buffer,
                corrupt,
                slot,
            } => {
                let comp = self.comp(*c);
                let (bytes, null, decoded) = self.corrupted(*buffer, *corrupt);
                let before = slot.map_or(std::ptr::null_mut(), |s| self.state(s));
                let mut var = before;
                let p: *mut FmuState = if slot.is_some() {
                    &mut var
                } else {
                    std::ptr::null_mut()
                };
                let (b, n) = match null {
                    Some(n) => (std::ptr::null(), n),
                    None => (bytes.as_ptr(), bytes.len()),
                };
                // SAFETY: see above.
                let got = unsafe { fmi2DeSerializeFMUstate(comp, b, n, p) };
                let expect = self.check(comp, ANY, |m| {
                    let Some(snap) = decoded.filter(|_| slot.is_some()) else {
                        return Ok(ERROR);
                    };
                    put_state(m, before, var, snap)?;
                    Ok(OK)
                })?;
                if got == OK {
                    self.handles.push(var);
                }
                ("fmi2DeSerializeFMUstate", got, expect)
            }
            Call::DirectionalDerivative {
                c,
                unknown,
                known,
                null_unknown,
            } => {
                let comp = self.comp(*c);
                let (kv, dv): (Vec<u32>, Vec<f64>) = known.iter().copied().unzip();
                let mut out = vec![f64::NAN; unknown.len()];
                // SAFETY: see above.
                let got = unsafe {
                    fmi2GetDirectionalDerivative(
                        comp,
                        ptr(unknown, *null_unknown),
                        unknown.len(),
                        kv.as_ptr(),
                        kv.len(),
                        dv.as_ptr(),
                        out.as_mut_ptr(),
                    )
                };
                let expect = self.check(comp, GET, |m| {
                    if !unknown.is_empty() && *null_unknown {
                        return Ok(ERROR);
                    }
                    let input =
                        |vr: u32| variable(vr).is_some_and(|v| v.causality == Causality::Input);
                    if known.iter().any(|&(vr, x)| !input(vr) || !x.is_finite()) {
                        return Ok(ERROR);
                    }
                    let real_output = |vr: u32| {
                        variable(vr).is_some_and(|v| {
                            v.causality == Causality::Output && v.ty == VarType::Real
                        })
                    };
                    if !unknown.iter().all(|&vr| real_output(vr)) {
                        return Ok(ERROR);
                    }
                    // Overflow of the law's Jacobian times the seed (the law as oracle).
                    let jac = crate_model(&m.now).jacobian();
                    let col = |vr: u32| {
                        follower_model::vars::INPUTS
                            .iter()
                            .position(|i| i.raw() == vr)
                            .expect("an input")
                    };
                    let overflow = unknown.iter().any(|&vr| {
                        let v = follower_model::vars::Vr::from_raw(vr).expect("an output");
                        let row =
                            follower_model::model::jacobian_row(&jac, v).expect("a Real output");
                        let d: f64 = known.iter().map(|&(k, dv)| row[col(k)] * dv).sum();
                        !d.is_finite()
                    });
                    if overflow {
                        return Ok(ERROR);
                    }
                    if got == OK {
                        expect!(
                            out.iter().all(|x| x.is_finite()),
                            "directional derivative {out:?}"
                        );
                    }
                    Ok(OK)
                })?;
                ("fmi2GetDirectionalDerivative", got, expect)
            }
            Call::SetRealInputDerivatives(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above (nvr = 0 with null arrays).
                let got = unsafe {
                    fmi2SetRealInputDerivatives(
                        comp,
                        std::ptr::null(),
                        0,
                        std::ptr::null(),
                        std::ptr::null(),
                    )
                };
                let expect = self.check(comp, SET, |_| Ok(ERROR))?;
                ("fmi2SetRealInputDerivatives", got, expect)
            }
            Call::GetRealOutputDerivatives(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above (nvr = 0 with null arrays).
                let got = unsafe {
                    fmi2GetRealOutputDerivatives(
                        comp,
                        std::ptr::null(),
                        0,
                        std::ptr::null(),
                        std::ptr::null_mut(),
                    )
                };
                let expect = self.check(comp, OUTPUT_DERIVATIVES, |_| Ok(ERROR))?;
                ("fmi2GetRealOutputDerivatives", got, expect)
            }
            Call::DoStep { c, offset, h } => {
                let comp = self.comp(*c);
                let now = self.live.get(&comp.addr()).map_or(0.0, |m| m.now.time);
                let t = now + offset * now.abs().max(1.0);
                // SAFETY: see above.
                let got = unsafe { fmi2DoStep(comp, t, *h, FALSE) };
                let expect = self.check(comp, DO_STEP, |m| {
                    let tol = |t: f64| 1e-9 * t.abs().max(1.0);
                    let next = now + h;
                    let bad = !t.is_finite()
                        || !h.is_finite()
                        || *h <= 0.0
                        || (t - now).abs() > tol(now)
                        || m.stop.is_some_and(|s| next > s + tol(s))
                        || !next.is_finite();
                    if bad {
                        m.mode = Error;
                        return Ok(ERROR);
                    }
                    m.now.time = next;
                    Ok(OK)
                })?;
                ("fmi2DoStep", got, expect)
            }
            Call::CancelStep(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above.
                let got = unsafe { fmi2CancelStep(comp) };
                let expect = self.check(comp, CANCEL_STEP, |_| Ok(OK))?;
                ("fmi2CancelStep", got, expect)
            }
            Call::GetStatus {
                c,
                which,
                kind,
                null_value,
            } => {
                let comp = self.comp(*c);
                let (mut st, mut re, mut int, mut b) = (-1 as Status, f64::NAN, -1 as c_int, -1);
                let mut s: *const c_char = std::ptr::null();
                let k = *kind;
                let nv = *null_value;
                fn out<T>(v: &mut T, null: bool) -> *mut T {
                    if null { std::ptr::null_mut() } else { v }
                }
                // SAFETY: see above.
                let (function, got) = unsafe {
                    match which {
                        StatusFn::Status => {
                            ("fmi2GetStatus", fmi2GetStatus(comp, k, out(&mut st, nv)))
                        }
                        StatusFn::Real => (
                            "fmi2GetRealStatus",
                            fmi2GetRealStatus(comp, k, out(&mut re, nv)),
                        ),
                        StatusFn::Integer => (
                            "fmi2GetIntegerStatus",
                            fmi2GetIntegerStatus(comp, k, out(&mut int, nv)),
                        ),
                        StatusFn::Boolean => (
                            "fmi2GetBooleanStatus",
                            fmi2GetBooleanStatus(comp, k, out(&mut b, nv)),
                        ),
                        StatusFn::String => (
                            "fmi2GetStringStatus",
                            fmi2GetStringStatus(comp, k, out(&mut s, nv)),
                        ),
                    }
                };
                let expect = self.check(comp, STATUS, |m| {
                    if nv {
                        return Ok(ERROR);
                    }
                    Ok(match which {
                        StatusFn::Real if k == 2 => {
                            expect!(
                                re == m.now.time,
                                "fmi2LastSuccessfulTime = {re}, time {}",
                                m.now.time
                            );
                            OK
                        }
                        StatusFn::Boolean if k == 3 => {
                            expect!(b == FALSE, "fmi2Terminated = {b}");
                            OK
                        }
                        _ => DISCARD,
                    })
                })?;
                (function, got, expect)
            }
        })
    }
}
