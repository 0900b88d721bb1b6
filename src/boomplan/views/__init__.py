"""Views of a plan (each module imports its heavy dependency only when called)."""
