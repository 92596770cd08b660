"""``astar-kit rubric``: the rubric page (docs/rubric.md), or a rubric file to edit."""
