//! The debug-logging categories the model descriptions declare: the FMI layer's
//! [`LogCategory`](fmi2cs::LogCategory) with a description each, for FMI 2.0 and FMI 3.0.

/// Names and descriptions of [`LogCategory`](fmi2cs::LogCategory), in its order.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    (
        "logEvents",
        "Mode changes, the resource location, the first engagement of the v_min guard (Remark 2)",
    ),
    (
        "logStatusWarning",
        "Messages of calls that return fmi2Warning",
    ),
    (
        "logStatusError",
        "Messages of calls that return fmi2Error: illegal call sequences, bad arguments, rejected values",
    ),
    (
        "logEnvelope",
        "The first failure of each condition of the envelope (envelope_flags), once each, with its time and values",
    ),
];

/// [`LOG_CATEGORIES`] as the FMI 3.0 description declares them (the same names; the statuses
/// are FMI 3.0's).
pub const LOG_CATEGORIES3: [(&str, &str); 4] = [
    LOG_CATEGORIES[0],
    (
        "logStatusWarning",
        "Messages of calls that return fmi3Warning",
    ),
    (
        "logStatusError",
        "Messages of calls that return fmi3Error: illegal call sequences, bad arguments, rejected values",
    ),
    LOG_CATEGORIES[3],
];
