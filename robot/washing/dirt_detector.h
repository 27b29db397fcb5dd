// Placeholder: filled in by the washing-data work (issue 10).
#pragma once
