# hardware tests
