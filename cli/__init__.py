"""Command-line front end of nhplan (installed as the import package ``nhplan_cli``)."""
