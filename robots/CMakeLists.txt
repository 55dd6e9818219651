# Robot and sensor plugins (robots/<name>/) are added here as they are written.
