//! Shared helpers of the integration suite live in `integration/`.
