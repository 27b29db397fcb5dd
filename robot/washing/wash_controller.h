// Placeholder: filled in by the washing-optimisation work (issue 11).
#pragma once
