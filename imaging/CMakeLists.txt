# fragkit::imaging and fragscan (issue 3).
