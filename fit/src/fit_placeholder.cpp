// Placeholder translation unit until the fit library lands (issue 2).
