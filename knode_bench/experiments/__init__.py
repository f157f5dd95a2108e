"""Task bodies: plain functions of a composed config, called by tasks/ and by the tests."""
