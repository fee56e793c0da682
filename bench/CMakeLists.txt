# filled in by the bench module
