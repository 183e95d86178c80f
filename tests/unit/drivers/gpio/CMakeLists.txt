# gpio tests
