// replaced by the measurer sources
