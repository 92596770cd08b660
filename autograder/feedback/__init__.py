"""Per-student feedback: pictures of runs, feedback.md and feedback.html."""
