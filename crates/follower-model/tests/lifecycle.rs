//! Instance lifetime in a test binary of its own: the resident set is per process, so no other
//! test may allocate concurrently while it is measured.

mod common;

use common::*;
use fmi::fmi2::instance::CoSimulation;
use follower_model::law::Params;

/// The resident set in KiB, from the `VmRSS:` line of /proc/self/status (which the kernel
/// states in kB whatever the page size).
fn resident_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let line = status
        .lines()
        .find(|l| l.starts_with("VmRSS:"))
        .expect("a VmRSS line in /proc/self/status");
    let mut fields = line.split_whitespace().skip(1);
    let kib = fields.next().and_then(|n| n.parse().ok());
    assert_eq!(fields.next(), Some("kB"), "unexpected unit in `{line}`");
    kib.unwrap_or_else(|| panic!("cannot parse `{line}`"))
}

/// 10,000 instantiate/free cycles (each with a step and an FMU state) must not grow the resident
/// set: leaking even one 300-byte instance per cycle would add about 3 MiB, so 2 MiB of slack
/// (allocator and loader noise) detects a leak of any instance. `make memcheck-rust` sets
/// `FMU_LIFECYCLE_CYCLES` lower (10,000 cycles take over 20 minutes under valgrind); valgrind's
/// leak check then finds a leak of even one cycle, and the resident-set bound is not asserted.
#[test]
fn ten_thousand_instantiate_free_cycles_do_not_leak() {
    let cycles: usize = std::env::var("FMU_LIFECYCLE_CYCLES")
        .map(|s| s.parse().expect("FMU_LIFECYCLE_CYCLES is a count"))
        .unwrap_or(10_000);
    let imp = import(packed_fmu());
    let p = Params::default();
    let cycle = |i: usize| {
        let mut inst = start(&imp, "cycle", &p, 0.0);
        set_inputs(&mut inst, &input_sequence(1)[0]);
        inst.do_step(0.0, 0.01, true).unwrap();
        let s = inst.get_fmu_state().unwrap();
        let bytes = inst.serialize_fmu_state(&s).unwrap();
        assert_eq!(
            bytes.len(),
            follower_model::snapshot::serialized_size(),
            "cycle {i}"
        );
    };
    for i in 0..500.min(cycles) {
        cycle(i);
    }
    let before = resident_kib();
    for i in 0..cycles {
        cycle(i);
    }
    let grown = resident_kib().saturating_sub(before);
    eprintln!("resident set growth over {cycles} cycles: {grown} KiB");
    if cycles >= 10_000 {
        assert!(
            grown < 2048,
            "resident set grew by {grown} KiB over {cycles} cycles"
        );
    }
}
