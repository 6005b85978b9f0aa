# Shared helpers for the rules. Values reach jobs through params:, never through globals read
# inside shell commands.


def config_json(section=None):
    """Canonical JSON of the validated config (or one section), for params:."""
    from sheared.provenance import canonical_json

    return canonical_json(config if section is None else config[section])


# Conda environment of every rule (used only with --sdm conda).
SHEARED_ENV = "../envs/sheared.yaml"
