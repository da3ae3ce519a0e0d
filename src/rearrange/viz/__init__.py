"""Pictures: instances, region graphs, plans as stills and animations."""
