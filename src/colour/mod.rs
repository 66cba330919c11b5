//! Colour science from the lecture (placeholder; see issue on colour).
